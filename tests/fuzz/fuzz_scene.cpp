// libFuzzer harness: the scene parser on arbitrary TOML text. A SceneError is the expected
// answer to bad input; anything else escaping (another exception, a crash, a sanitizer report,
// a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const couette::Scene s = couette::parse_scene(text, "fuzz.toml");
    s.validate(); // an accepted scene must stay valid
  } catch (const couette::SceneError&) {}
  return 0;
}
