// Frames per second of the offscreen path (OSMesa, llvmpipe) at 1280x720, for synthetic
// snapshots of the R25 and R200 sizes. Run: ./build/tests/bench/couette_bench_render
#include <benchmark/benchmark.h>

#include <utility>

#include "render/frame.hpp"
#include "render/offscreen.hpp"
#include "tests/snapshot_fixtures.hpp"

using namespace couette;

namespace {
constexpr int W = 1280, H = 720;

OffscreenContext& context() {
  static OffscreenContext ctx(W, H);
  return ctx;
}

// state.range(0): 0 = R25 (~1500 grains), 1 = R200 (~15700); range(1): colouring;
// range(2): 1 = composed frame with plots, legend, caption; 0 = grains only; range(3): 1 = the
// whole ring from the sector (the classroom's view: one instanced draw of 4 rotations).
void BM_Frame(benchmark::State& state) {
  OffscreenContext& ctx = context();
  static FrameComposer fc(H);
  static const Snapshot r25 = fixtures::synthetic_annulus(25, 0.25);
  static const Snapshot r200 = fixtures::synthetic_annulus(200, 1.0 / 24);
  // Two snapshots of different steps in turn: a live window draws a new one every frame, so
  // the renderer's reuse of unchanged buffers must not flatter the figure.
  Snapshot s = state.range(0) == 0 ? r25 : r200, next = s;
  next.step = s.step + 1;
  FrameOptions o;
  o.draw.colouring = Colouring(state.range(1));
  o.plots = o.legend = o.caption = state.range(2) == 1;
  o.draw.replicate = state.range(3) == 1;
  for (auto _ : state) {
    std::swap(s, next);
    fc.draw(s, o, W, H);
    RgbImage img = ctx.read(); // includes glFinish: the frame is really drawn
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["grains"] = double(s.x.size());
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
} // namespace

BENCHMARK(BM_Frame)
    ->ArgNames({"R200", "colouring", "panel", "ring"})
    ->Args({0, 0, 0, 0})
    ->Args({0, 1, 0, 0})
    ->Args({0, 0, 1, 0})
    ->Args({0, 0, 0, 1})
    ->Args({0, 1, 0, 1})
    ->Args({1, 0, 0, 0})
    ->Args({1, 1, 0, 0})
    ->Args({1, 0, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
