// Particle-steps per second of the full DEM step (forces + integration + neighbour maintenance)
// on dense sheared packings, single thread. The peer is LAMMPS (gran/hooke/history) on the same
// N; scripts/bench.sh runs both and prints the ratios.
//
// The scene. A dense random packing (dense_box_grains, phi = 0.82, d uniform in [0.8, 1.2]) in a
// periodic box, with the SPEC material: mu = 0.4, e = 0.1, kt/kn = 0.5, kappa = 1e4,
// dt = tc/50. LAMMPS shears its box with Lees-Edwards boundaries; couette has none, so the
// shear here is a forced periodic one (a "Kolmogorov" flow with a triangular profile):
// every `kDriveEvery` steps each grain's x velocity is relaxed by a fraction kDriveAlpha
// towards U(y) = gd Ly (1/4 - |y/Ly - 1/2|), whose shear rate is +-gd everywhere, gd = 0.05 as
// in the peer. It acts like a drag towards a steady shear field: contacts open, close and slide
// and grains change neighbours at a steady rate, so the list is rebuilt at a realistic rate. The
// drive costs O(n) every kDriveEvery steps and is inside the timing.
//
// Counters: contacts_per_grain is z = 2 C / n (as LAMMPS's compute contact/atom), at the end.
// Each benchmark starts from a copy of a warmed-up world (cached per n and integrator, sheared
// to a strain of about 0.1 first), then times single steps.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <map>
#include <numbers>
#include <memory>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"
#include "sim/scene.hpp"

// Callgrind's client requests (no-ops outside valgrind): the timed loop alone is instrumented
// when run with --instr-atstart=no, so the warm-up runs at valgrind's bare speed.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define CB_INSTRUMENT_ON() CALLGRIND_START_INSTRUMENTATION
#define CB_INSTRUMENT_OFF() CALLGRIND_STOP_INSTRUMENTATION
#else
#define CB_INSTRUMENT_ON()
#define CB_INSTRUMENT_OFF()
#endif

using namespace couette;

namespace {

double env_or(const char* name, double def) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : def;
}
// 0.80, not 0.82: the peer's packed state is at 0.800 (in.prep brings it to P = 1 with friction
// on). At 0.82 the frictional sheared packing carries P ~ 15-60, i.e. kn/P of a few hundred
// instead of the SPEC's 1e4. The CB_* variables are for exploring, the defaults are the figures.
const double kPhi = env_or("CB_PHI", 0.80);
const double kShearRate = env_or("CB_GD", 0.05);
constexpr int kDriveEvery = 10;
const double kDriveAlpha = env_or("CB_ALPHA", 0.02);
const int kWarmSteps = static_cast<int>(env_or("CB_WARM", 5000));

struct Packing {
  Grains g;
  double Lx = 0, Ly = 0;
};

// Packings are cached in memory, and on disk when CB_CACHE_DIR is set (for callgrind runs,
// where building the packing would dominate).
const Packing& packing(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Packing>> cache;
  auto& p = cache[n];
  if (p) return *p;
  p = std::make_unique<Packing>();
  const char* dir = std::getenv("CB_CACHE_DIR");
  const std::string file =
      dir ? std::string(dir) + "/packing_" + std::to_string(n) + "_" + std::to_string(kPhi) + ".bin"
          : "";
  if (!file.empty()) {
    if (std::FILE* f = std::fopen(file.c_str(), "rb")) {
      double hdr[2];
      bool ok = std::fread(hdr, sizeof hdr, 1, f) == 1;
      p->Lx = hdr[0];
      p->Ly = hdr[1];
      for (std::size_t i = 0; ok && i < n; ++i) {
        double v[3];
        ok = std::fread(v, sizeof v, 1, f) == 1;
        if (ok) p->g.add(v[0], v[1], v[2]);
      }
      std::fclose(f);
      if (ok) return *p;
      p->g = Grains{};
    }
  }
  p->g = dense_box_grains(n, kPhi, 1234, p->Lx, p->Ly);
  if (!file.empty())
    if (std::FILE* f = std::fopen(file.c_str(), "wb")) {
      const double hdr[2] = {p->Lx, p->Ly};
      std::fwrite(hdr, sizeof hdr, 1, f);
      for (std::size_t i = 0; i < n; ++i) {
        const double v[3] = {p->g.x[i], p->g.y[i], p->g.r[i]};
        std::fwrite(v, sizeof v, 1, f);
      }
      std::fclose(f);
    }
  return *p;
}

// Relaxes vx towards the triangular shear profile (see the header comment).
void drive(World& w, double Ly) {
  Grains& g = w.grains_mut();
  const double inv = 1.0 / Ly;
  for (std::size_t i = 0; i < g.n_free; ++i) {
    const double u = g.y[i] * inv - std::floor(g.y[i] * inv);
    const double U = kShearRate * Ly * (0.25 - std::abs(u - 0.5));
    g.vx[i] += kDriveAlpha * (U - g.vx[i]);
  }
}

// The timed unit; not inlined so that callgrind can collect it alone
// (valgrind --tool=callgrind --toggle-collect='*timed_step*').
[[gnu::noinline]] void timed_step(World& w, double Ly) {
  w.step();
  if (w.step_count() % kDriveEvery == 0) drive(w, Ly);
}

// dt_over_tc 0: the scenes' default (run.dt_over_tc, 0.12 tc), the step users run.
WorldConfig bench_config(Integrator integ, double skin, double dt_over_tc = 0) {
  WorldConfig c;
  c.material.mu = 0.4;
  c.material.e = 0.1;
  c.material.kt_over_kn = 0.5;
  c.material.kappa = 1e4;
  c.integrator = integ;
  c.dt_over_tc = dt_over_tc > 0 ? dt_over_tc : default_scene().num("run.dt_over_tc");
  if (skin > 0) c.skin = skin;
  return c;
}

World make_world(std::size_t n, Integrator integ, double skin, double dt_over_tc) {
  const Packing& p = packing(n);
  Grains g = p.g;
  // Start on the shear profile with a small random velocity on top.
  std::mt19937_64 rng(42);
  std::normal_distribution<double> gauss(0.0, 0.01);
  for (std::size_t i = 0; i < g.n_free; ++i) {
    const double u = g.y[i] / p.Ly;
    g.vx[i] = kShearRate * p.Ly * (0.25 - std::abs(u - 0.5)) + gauss(rng);
    g.vy[i] = gauss(rng);
  }
  Domain dom;
  dom.kind = Domain::Kind::PeriodicBox;
  dom.Lx = p.Lx;
  dom.Ly = p.Ly;
  return World(std::move(g), dom, bench_config(integ, skin, dt_over_tc));
}

const World& warmed(std::size_t n, Integrator integ, double skin, double dt_over_tc) {
  static std::map<std::tuple<std::size_t, int, double, double>, std::unique_ptr<World>> cache;
  auto& w = cache[{n, static_cast<int>(integ), skin, dt_over_tc}];
  if (!w) {
    w = std::make_unique<World>(make_world(n, integ, skin, dt_over_tc));
    for (int k = 0; k < kWarmSteps; ++k) {
      w->step();
      if (w->step_count() % kDriveEvery == 0) drive(*w, packing(n).Ly);
    }
  }
  return *w;
}

// Mean normal stress (2D: force per length) from the contacts: (1/2A) sum fn |x_j - x_i|.
double contact_pressure(const World& w) {
  double s = 0;
  for (const auto& p : w.pairs())
    if (p.touching) s += p.fn * w.geometry(p).dist;
  return s / (2 * w.domain().Lx * w.domain().Ly);
}

// FNV-1a over the bits of the state in grain-id order: CB_DIGEST=1 prints it after each run, so
// an optimisation can be checked to leave the trajectory bit for bit unchanged.
std::uint64_t digest(const World& w) {
  const Grains& g = w.grains();
  std::vector<std::size_t> by_id(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) by_id[g.id[i]] = i;
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i : by_id)
    for (double v : {g.x[i], g.y[i], g.vx[i], g.vy[i], g.w[i], g.ax[i], g.ay[i], g.wa[i]}) {
      std::uint64_t b;
      std::memcpy(&b, &v, sizeof b);
      h = (h ^ b) * 1099511628211ull;
    }
  return h;
}

// The counters every step benchmark reports, over the steps since s0 and the rebuilds since r0;
// returns the number of steps timed.
double step_counters(benchmark::State& state, const World& w, std::uint64_t s0, std::uint64_t r0) {
  const double steps = static_cast<double>(w.step_count() - s0);
  const double nf = static_cast<double>(w.grains().n_free);
  state.counters["particle_steps_per_second"] =
      benchmark::Counter(nf * steps, benchmark::Counter::kIsRate);
  // seconds per (1e-9 particle-steps) = ns per particle-step
  state.counters["ns_per_particle_step"] = benchmark::Counter(
      nf * steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["contacts_per_grain"] = 2.0 * static_cast<double>(w.contact_count()) / nf;
  state.counters["pairs_per_grain"] = static_cast<double>(w.pairs().size()) / nf;
  state.counters["rebuilds_per_1000_steps"] =
      1000.0 * static_cast<double>(w.rebuilds() - r0) / steps;
  return steps;
}

void run_bench(benchmark::State& state, std::size_t n, Integrator integ, double skin, int threads,
               double dt_over_tc) {
  World w = warmed(n, integ, skin, dt_over_tc);
  w.set_threads(threads); // the trajectory is the same for any count: one warmed state serves all
  const double Ly = packing(n).Ly;
  const auto r0 = w.rebuilds();
  const auto s0 = w.step_count();
  CB_INSTRUMENT_ON();
  for (auto _ : state) timed_step(w, Ly);
  CB_INSTRUMENT_OFF();
  const double steps = step_counters(state, w, s0, r0);
  state.counters["pressure"] = contact_pressure(w);
  state.counters["max_overlap"] = w.max_overlap_seen();
  state.counters["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  if (std::getenv("CB_DIGEST"))
    std::fprintf(stderr, "digest n=%zu %s steps=%.0f %016llx\n", w.grains().size(),
                 integ == Integrator::Gear ? "gear" : "verlet", steps,
                 static_cast<unsigned long long>(digest(w)));
}

void BM_Step(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto integ = state.range(1) ? Integrator::Verlet : Integrator::Gear;
  const double skin = static_cast<double>(state.range(2)) / 100.0;
  const int threads = state.range(3) > 0 ? static_cast<int>(state.range(3)) : 1;
  // dt in thousandths of tc (0: the scenes' default, 0.12 tc); a run without the argument (the
  // BM_Profile and BM_SkinScan lists) keeps the box's customary tc/50.
  const double dt = state.range(4) > 0 ? static_cast<double>(state.range(4)) / 1000.0 : 0.0;
  state.SetLabel(integ == Integrator::Gear ? "gear" : "verlet");
  run_bench(state, n, integ, skin, threads, dt);
}

// Cost and quality of the dense packing builder (one iteration = one packing).
void BM_Packing(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  double Lx = 0, Ly = 0;
  Grains g;
  for (auto _ : state) g = dense_box_grains(n, kPhi, 1234, Lx, Ly);
  Domain dom;
  dom.kind = Domain::Kind::PeriodicBox;
  dom.Lx = Lx;
  dom.Ly = Ly;
  WorldConfig cfg = bench_config(Integrator::Verlet, 0);
  cfg.material.mu = 0;
  World w(std::move(g), dom, cfg);
  double area = 0, hmax = 0;
  for (std::size_t i = 0; i < w.grains().size(); ++i)
    area += std::numbers::pi * w.grains().r[i] * w.grains().r[i];
  for (const auto& p : w.pairs())
    if (p.touching) hmax = std::max(hmax, w.geometry(p).h);
  state.counters["phi"] = area / (Lx * Ly);
  state.counters["contacts_per_grain"] =
      2.0 * static_cast<double>(w.contact_count()) / static_cast<double>(n);
  state.counters["max_overlap"] = hmax / w.mean_diameter();
  state.counters["pressure"] = contact_pressure(w);
}

// ---------------------------------------------------------------------------------------------
// BM_Cell: what users run. The annular cell RN (assets/scenes/couette_RN.toml, N = Ri) from its
// prepared state (`couette prepare assets/scenes/couette_RN.toml --out $CB_CELL_DIR/prepare_RN`,
// scripts/bench.sh makes them), sheared at V_theta = 2.5 with the scene's defaults (Verlet,
// dt = 0.12 tc, its skin unless the skin argument is set), the ShearRun's bookkeeping on every
// step and a profile sample at the SPEC's rate (200 samples over a wall travel of 200: one every
// 1 / (V_theta dt) steps). Each benchmark starts from a copy of the state sheared CB_CELL_WARM
// steps (default 2000) past the preparation.
const int kCellWarm = static_cast<int>(env_or("CB_CELL_WARM", 2000));
constexpr double kCellV = 2.5;

Scene cell_scene(int R) {
  return load_scene(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/couette_R" +
                    std::to_string(R) + ".toml");
}

// Measuring without end: a travel of 200 x 1000 with 200 x 1000 samples keeps the SPEC's
// sample spacing and never reaches done().
// A skin argument (> 0) holds the skin fixed; 0 is the scene's choice (run.adapt_skin).
ShearRun cell_run(World& w, const Scene& scene, double skin) {
  ShearParams p = shear_params(scene, true, 0);
  if (skin > 0) p.adapt_skin = false;
  p.V_theta = kCellV;
  p.transient_travel = 0;
  p.measure_travel = 200.0 * 1000;
  p.samples = 200 * 1000;
  return ShearRun(w, p, profile_options(scene));
}

// The prepared state of cell R with the scene's stepping (skin: 0 the scene's), sheared
// kCellWarm steps; nullptr (and why) without a prepared state.
const World* warmed_cell(int R, double skin, std::string& why) {
  static std::map<std::pair<int, double>, std::unique_ptr<World>> cache;
  auto& w = cache[{R, skin}];
  if (w) return w.get();
  const char* dir = std::getenv("CB_CELL_DIR");
  const std::string file = std::string(dir ? dir : "build-bench/e2e") + "/prepare_R" +
                           std::to_string(R) + "/prepared.ckpt";
  const Scene scene = cell_scene(R);
  try {
    w = std::make_unique<World>(load_checkpoint(file));
  } catch (const std::exception& e) {
    why = "no prepared state (" + std::string(e.what()) + "): couette prepare " +
          "assets/scenes/couette_R" + std::to_string(R) + ".toml --out <CB_CELL_DIR>/prepare_R" +
          std::to_string(R);
    return nullptr;
  }
  CheckpointIO::change_stepping(*w, scene.integrator(), scene.num("run.dt_over_tc"),
                                skin > 0 ? skin : scene.num("run.skin"));
  ShearRun run = cell_run(*w, scene, skin);
  for (int k = 0; k < kCellWarm; ++k) {
    w->step();
    run.after_step();
  }
  return w.get();
}

// The timed unit of BM_Cell (callgrind: --toggle-collect='*timed_cell_step*').
[[gnu::noinline]] void timed_cell_step(World& w, ShearRun& run) {
  w.step();
  run.after_step();
}

void BM_Cell(benchmark::State& state) {
  const int R = static_cast<int>(state.range(0));
  const int threads = std::max<int>(1, static_cast<int>(state.range(1)));
  const double skin = static_cast<double>(state.range(2)) / 100.0;
  std::string why;
  const World* start = warmed_cell(R, skin, why);
  if (!start) {
    state.SkipWithError(why.c_str());
    return;
  }
  World w = *start;
  w.set_threads(threads);
  const Scene scene = cell_scene(R);
  ShearRun run = cell_run(w, scene, skin);
  const auto r0 = w.rebuilds();
  const auto s0 = w.step_count();
  const int samples0 = run.profiles().samples();
  CB_INSTRUMENT_ON();
  for (auto _ : state) timed_cell_step(w, run);
  CB_INSTRUMENT_OFF();
  const double steps = step_counters(state, w, s0, r0);
  state.counters["n"] = static_cast<double>(w.grains().n_free);
  state.counters["samples_per_1000_steps"] =
      1000.0 * static_cast<double>(run.profiles().samples() - samples0) / steps;
  state.counters["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  state.counters["skin"] = w.config().skin;
  // Simulated time per second of the step: what a user waits for.
  state.counters["sim_time_per_second"] =
      benchmark::Counter(steps * w.dt(), benchmark::Counter::kIsRate);
}

} // namespace

BENCHMARK(BM_Packing)->Arg(1500)->Arg(15700)->Iterations(1)->Unit(benchmark::kSecond);

#ifdef _OPENMP
// What the team step's synchronisation costs on this machine, with no work: one parallel region
// (fork and join) and `barriers` barriers inside it, as World::step on several threads has (two).
// This is the floor under a step's time on 2 threads: tests/bench/RESULTS.md sets it against the
// step's own time to bound 2 threads / 1 thread.
void BM_TeamSync(benchmark::State& state) {
  const int nt = static_cast<int>(state.range(0)), barriers = static_cast<int>(state.range(1));
  struct alignas(64) Slot {
    std::uint64_t v;
  };
  std::vector<Slot> slots(static_cast<std::size_t>(nt));
  for (auto _ : state) {
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num();
      for (int b = 0; b < barriers; ++b) {
        ++slots[t].v;
#pragma omp barrier
      }
      ++slots[t].v;
    }
    benchmark::DoNotOptimize(slots.data());
  }
}
BENCHMARK(BM_TeamSync)
    ->ArgNames({"threads", "barriers"})
    ->ArgsProduct({{2}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
#endif

// Args: n, integrator (0 Gear, 1 Verlet), skin in hundredths of a mean diameter (0: default),
// threads of the step, dt in thousandths of tc (120: the scenes' default, with which BM_Cell
// compares; 20: tc/50, the peer's customary step; Gear's stability limit is below 0.12 tc).
// Wall-clock time (UseRealTime): the step's other threads are not the benchmark's, so CPU time
// of the calling thread would flatter them.
BENCHMARK(BM_Step)
    ->ArgNames({"n", "verlet", "skin", "threads", "dt"})
    ->ArgsProduct({{1500, 3100, 8000, 15700}, {1}, {0}, {1, 2}, {120, 20}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Step)
    ->ArgNames({"n", "verlet", "skin", "threads", "dt"})
    ->ArgsProduct({{1500, 3100, 8000, 15700}, {0}, {0}, {1, 2}, {20}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// Fixed work (1000 steps) for instruction and cache-miss counts (callgrind), n = 1500, 3100 and
// 15700: run with --benchmark_filter=BM_Profile/n:N/verlet:V/skin:0/threads:1/ (threads:2 for
// CB_DIGEST: the same digest as threads:1). At tc/50, as before the dt argument.
BENCHMARK(BM_Step)
    ->Name("BM_Profile")
    ->ArgNames({"n", "verlet", "skin", "threads", "dt"})
    ->ArgsProduct({{1500, 3100, 15700}, {0, 1}, {0, 10}, {1, 2}, {20}})
    ->Iterations(1000)
    ->Unit(benchmark::kMillisecond);
// Skin scan (run with --benchmark_filter=BM_SkinScan).
BENCHMARK(BM_Step)
    ->Name("BM_SkinScan")
    ->ArgNames({"n", "verlet", "skin", "threads", "dt"})
    ->ArgsProduct({{8000}, {0, 1}, {5, 10, 15, 20, 30, 50}, {1}, {20}})
    ->Unit(benchmark::kMillisecond);
// Args: the cell's Ri (25, 50, 100, 200: n = 1500, 3100, 8000, 15700), threads, skin in
// hundredths of a mean diameter (0: the scene's run.skin).
BENCHMARK(BM_Cell)
    ->ArgNames({"R", "threads", "skin"})
    ->ArgsProduct({{25, 50, 100, 200}, {1, 2}, {0}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// Fixed work (1000 steps) of the cell for callgrind.
BENCHMARK(BM_Cell)
    ->Name("BM_CellProfile")
    ->ArgNames({"R", "threads", "skin"})
    ->ArgsProduct({{25, 50, 200}, {1, 2}, {0, 10, 30, 50}})
    ->Iterations(1000)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
