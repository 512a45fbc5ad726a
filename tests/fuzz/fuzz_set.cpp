// libFuzzer harness: `--set` assignments, one per line, applied in order to the default scene
// (each is validated with the whole scene, as on the command line).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  couette::Scene s = couette::default_scene();
  s.source = "fuzz";
  std::string line;
  while (std::getline(in, line)) {
    try {
      s.set(line);
    } catch (const couette::SceneError&) {}
  }
  s.validate(); // a rejected assignment leaves the scene as it was: still valid
  return 0;
}
