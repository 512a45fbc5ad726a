// libFuzzer harness: the checkpoint loader. The first byte picks the mode:
//  even: the rest is a whole file (header, payload, checksum), as read from disk;
//  odd:  the rest is a payload, wrapped in a valid header and checksum, so that mutations of a
//        real checkpoint reach the field parser and the world's constructor past the checksum.
// A CheckpointError is the expected answer; anything else is a finding. An accepted checkpoint
// then has its scene validated and its protocol state decoded as `--resume` would.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "sim/checkpoint.hpp"
#include "sim/run_state.hpp"

namespace {
std::string wrap(const std::string& payload) {
  std::uint64_t h = 1469598103934665603ull; // FNV-1a, as sim/checkpoint.cpp
  for (unsigned char c : payload) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::string f("COUETTE\x1a", 8);
  const std::uint32_t version = couette::kCheckpointVersion, probe = 0x01020304u;
  const std::uint64_t n = payload.size();
  f.append(reinterpret_cast<const char*>(&version), 4);
  f.append(reinterpret_cast<const char*>(&probe), 4);
  f.append(reinterpret_cast<const char*>(&n), 8);
  f += payload;
  f.append(reinterpret_cast<const char*>(&h), 8);
  return f;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string bytes = (data[0] & 1) ? wrap(rest) : rest;
  try {
    couette::Checkpoint info;
    couette::World w = couette::CheckpointIO::deserialize(bytes, "fuzz.ckpt", &info);
    try {
      info.scene.validate();
    } catch (const couette::SceneError&) {}
    if (!info.state.empty()) (void)couette::decode_run_state(info.state, "fuzz.ckpt");
    // What was loaded saves and loads again (the scene is normalised: unknown keys dropped).
    const std::string again = couette::CheckpointIO::serialize(w, info);
    (void)couette::CheckpointIO::deserialize(again, "fuzz-again.ckpt", nullptr);
  } catch (const couette::CheckpointError&) {}
  return 0;
}
