// The same trajectory in every build: loads a checkpoint, steps it on one thread and prints a
// digest of the state (FNV-1a over the bytes of every grain field) and the rate. The native
// build (tests/) and the WebAssembly build (cmake/web.cmake, run by node) print the same digest
// when the step is bit for bit the same on both; ctest web.trajectory_matches_native compares.
// `couette_trajectory --save SCENE OUT` writes the scene's starting state (built natively
// once: a builder's random draws need not be the same in another standard library).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "sim/annulus.hpp"
#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/world.hpp"

namespace {

std::uint64_t fnv1a(const void* p, std::size_t n, std::uint64_t h) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t k = 0; k < n; ++k) {
    h ^= b[k];
    h *= 1099511628211ull;
  }
  return h;
}

template <class V> std::uint64_t mix(const V& v, std::uint64_t h) {
  return fnv1a(v.data(), v.size() * sizeof(v[0]), h);
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s CHECKPOINT STEPS [fields]\n", argv[0]);
    return 2;
  }
  try {
    if (std::string(argv[1]) == "--save" && argc == 4) {
      const couette::Scene scene = couette::load_scene(argv[2]);
      const std::string type = scene.str("scene.type");
      const couette::World w = type == "box"         ? couette::build_box(scene)
                               : type == "collision" ? couette::build_collision(scene)
                                                     : couette::build_annulus(scene);
      couette::CheckpointIO::save(w, couette::Checkpoint{scene, "{}"}, argv[3]);
      return 0;
    }
    couette::World w = couette::CheckpointIO::load(argv[1]);
    w.set_threads(1);
    const long steps = std::stol(argv[2]);
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) w.step();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const couette::Grains& g = w.grains();
    std::uint64_t h = 1469598103934665603ull;
    int k = 0;
    g.each_field([&](const auto& field) {
      h = mix(field, h);
      // A fourth argument lists each field's own digest, to find where two builds part.
      if (argc > 3) std::printf("field %d %016llx\n", k, static_cast<unsigned long long>(mix(field, 0)));
      ++k;
    });
    std::printf("digest %016llx\n", static_cast<unsigned long long>(h));
    std::printf("grains %zu steps %ld seconds %.3f particle_steps_per_second %.4g\n", g.size(),
                steps, s, double(g.size()) * double(steps) / s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trajectory: %s\n", e.what());
    return 2;
  }
}
