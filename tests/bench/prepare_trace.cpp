// Where the time of `couette prepare` goes (issue 7): builds a scene's annular cell and runs its
// Preparation, printing every EVERY time units the phase, steps, rebuilds, CPU seconds and the
// quantities the equilibrium checks read. A measuring tool, not a test.
//   prepare_trace SCENE EVERY [key=value ...]
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "sim/annulus.hpp"
#include "sim/protocol.hpp"

using namespace couette;

static double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: prepare_trace SCENE EVERY [key=value ...]\n");
    return 2;
  }
  try {
    Scene s = load_scene(argv[1]);
    for (int k = 3; k < argc; ++k) s.set(argv[k]);
    const double every = std::atof(argv[2]);
    World w = build_annulus(s);
    Preparation prep(w, prepare_params(s));
    std::printf("# n_free %zu dt %.4g Ro %.3f\n", w.grains().n_free, w.dt(), w.walls().Ro);
    std::printf("# t steps rebuilds cpu phase Ro Ro_rate ke sigma_rr/P imbalance nu\n");
    double next = 0;
    while (!prep.done()) {
      prep.advance(100);
      if (w.time() >= next || prep.done()) {
        next = w.time() + every;
        const PrepareReport r = prep.report();
        std::printf("%8.2f %9llu %6llu %7.1f %-8s %9.4f %10.3e %9.3e %7.4f %9.2e %.4f\n", r.time,
                    static_cast<unsigned long long>(r.steps),
                    static_cast<unsigned long long>(w.rebuilds()), cpu_seconds(), prep.phase(),
                    r.Ro, r.wall_speed, r.kinetic_per_grain, r.sigma_rr, r.torque_imbalance,
                    r.solid_fraction);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prepare_trace: %s\n", e.what());
    return 1;
  }
}
