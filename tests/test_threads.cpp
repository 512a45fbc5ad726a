// The step on several threads: the same bits for two runs at one thread count, and for any
// count (the pair loop's two passes add each grain's forces in pair order whatever thread
// evaluated a pair; the integrators update grains independently). Compared are whole states
// after many rebuilds and renumberings, so a race or an order that depends on the split shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "sim/annulus.hpp"
#include "sim/checkpoint.hpp"
#include "test_util.hpp"

using namespace couette;

namespace {

// A frictional periodic box with spin (sliding contacts, seams, rebuilds, renumbering).
World sheared_box(Integrator integ, int threads) {
  BoxSpec b;
  b.n = 1600; // World uses at most one thread per 500 grains: up to 3 here
  b.phi = 0.7;
  b.spin = 1;
  Domain dom;
  dom.kind = Domain::Kind::PeriodicBox;
  Grains g = box_grains(b, dom.Lx, dom.Ly);
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.sort_every = 1;
  cfg.skin = 0.02; // a rebuild every few tens of steps: many rebuilds in a short run
  cfg.threads = threads;
  return World(std::move(g), dom, cfg);
}

// An annular sector under pressure control with a rotating inner wall (seam images, walls).
World walled_sector(Integrator integ, int threads) {
  AnnulusSpec a;
  a.Ri = 25;
  a.sector = 0.25;
  a.n = 1500;         // up to 3 threads (one per 500 grains)
  a.Ro_over_Ri = 2.0; // the deposit reaches about this: the wall meets it within the run
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.sort_every = 1;
  cfg.skin = 0.02;
  cfg.threads = threads;
  World w = build_annulus(a, cfg);
  w.walls_mut().P = 5;
  w.walls_mut().Omega = 0.2;
  // The deposit is at rest without contact: stir it, so that grains collide within the run.
  Grains& g = w.grains_mut();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (std::size_t i = 0; i < g.n_free; ++i) {
    g.vx[i] = gauss(rng);
    g.vy[i] = gauss(rng);
    g.w[i] = gauss(rng);
  }
  w.invalidate();
  return w;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every per-grain double array, the wall and the contact histories.
void expect_identical(const World& a, const World& b, const std::string& what) {
  std::vector<const std::vector<double>*> fa, fb;
  a.grains().each_field([&](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>) fa.push_back(&v);
  });
  b.grains().each_field([&](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>) fb.push_back(&v);
  });
  ASSERT_EQ(fa.size(), fb.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < fa.size(); ++k) differ += !same_bits(*fa[k], *fb[k]);
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " grain arrays differ";
  EXPECT_EQ(a.grains().id, b.grains().id) << what;
  EXPECT_EQ(a.walls().Ro, b.walls().Ro) << what;
  EXPECT_EQ(a.walls().inner_torque, b.walls().inner_torque) << what;
  ASSERT_EQ(a.pairs().size(), b.pairs().size()) << what;
  std::size_t pairs_differ = 0;
  for (std::size_t k = 0; k < a.pairs().size(); ++k) {
    const Pair &p = a.pairs()[k], &q = b.pairs()[k];
    pairs_differ += p.i != q.i || p.j != q.j || p.ut != q.ut || p.fn != q.fn || p.ft != q.ft ||
                    p.touching != q.touching;
  }
  EXPECT_EQ(pairs_differ, 0u) << what;
}

template <class Make> void check_counts(Make make, int steps, const char* scene) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    World one = make(integ, 1);
    one.run(steps);
    ASSERT_GT(one.rebuilds(), 3u) << "too few rebuilds to exercise renumbering";
    ASSERT_GT(one.contact_count(), 50u);
    // Two runs at 2 threads, one at 3 (an uneven split of grains and pairs).
    World a = make(integ, 2), b = make(integ, 2), c = make(integ, 3);
    ASSERT_EQ(a.threads(), 2);
    a.run(steps);
    b.run(steps);
    c.run(steps);
    const std::string what = std::string(scene) + ", " + to_string(integ);
    expect_identical(a, b, what + ": two runs at 2 threads");
    expect_identical(one, a, what + ": 2 threads against 1");
    expect_identical(one, c, what + ": 3 threads against 1");
  }
}

TEST(Threads, BoxIsBitIdenticalAcrossRunsAndThreadCounts) { check_counts(sheared_box, 250, "box"); }

TEST(Threads, WalledSectorIsBitIdenticalAcrossRunsAndThreadCounts) {
  check_counts(walled_sector, 250, "sector");
}

// The shear's adaptive skin chooses from the state only: the same skins, hence the same bits, for
// every thread count.
TEST(Threads, AdaptiveSkinIsBitIdenticalAcrossThreadCounts) {
  auto adaptive = [](Integrator integ, int threads) {
    World w = walled_sector(integ, threads);
    w.set_adaptive_skin(true);
    return w;
  };
  check_counts(adaptive, 400, "sector, adaptive skin");
  World one = adaptive(Integrator::Verlet, 1), two = adaptive(Integrator::Verlet, 2);
  one.run(400);
  two.run(400);
  EXPECT_NE(one.config().skin, 0.02) << "the skin was never chosen";
  EXPECT_EQ(one.config().skin, two.config().skin);
  EXPECT_EQ(one.build_step(), two.build_step());
}

// A checkpoint with the step of the last rebuild restored (what --resume does, RunStateIO)
// continues an adaptive run bit for bit, skins included.
TEST(Threads, AdaptiveSkinContinuesFromACheckpointBitForBit) {
  World w = walled_sector(Integrator::Verlet, 2);
  w.set_adaptive_skin(true);
  w.run(120);
  const std::string bytes = CheckpointIO::serialize(w, Checkpoint{});
  const std::uint64_t built = w.build_step();
  ASSERT_NE(built, World::kUnknownStep);
  World v = CheckpointIO::deserialize(bytes, "mem");
  EXPECT_EQ(v.build_step(), World::kUnknownStep) << "the world's file does not hold it";
  v.set_adaptive_skin(true);
  v.restore_build_step(built);
  v.set_threads(1);
  const std::uint64_t r0 = w.rebuilds();
  w.run(400);
  v.run(400);
  ASSERT_GT(w.rebuilds(), r0 + 2);
  EXPECT_EQ(w.config().skin, v.config().skin);
  expect_identical(w, v, "continued from a checkpoint");
}

// A thread count set after construction (a checkpoint loaded, the window) takes effect.
TEST(Threads, SetThreadsResolvesZeroToTheDefault) {
  World w = sheared_box(Integrator::Gear, 2);
  w.set_threads(0);
  EXPECT_GE(w.threads(), 1);
  w.set_threads(3);
  EXPECT_EQ(w.threads(), 3);
}

// The one-thread step corrects each block of grains as soon as the pairs of a higher owner
// begin, which needs the pairs sorted by owner, as every rebuild leaves them. Pairs reordered
// through pairs_mut() (tests only) make the step run its corrector after all the forces: the
// same step, its sums taken in another order (a few ulps), not grains corrected with half
// their forces.
TEST(Threads, StepOnReorderedPairsCorrectsAfterAllForces) {
  for (const Integrator integ : {Integrator::Gear, Integrator::Verlet}) {
    World a = sheared_box(integ, 1);
    a.run(300);
    const auto r = a.rebuilds();
    while (a.rebuilds() == r) a.step(); // just rebuilt: the next step needs no rebuild
    ASSERT_GT(a.contact_count(), 100u);
    World b = a;
    auto& pairs = b.pairs_mut();
    std::reverse(pairs.begin(), pairs.end());
    a.step();
    b.step();
    ASSERT_EQ(a.rebuilds(), r + 1);
    ASSERT_EQ(b.rebuilds(), r + 1);
    const Grains &ga = a.grains(), &gb = b.grains();
    double worst = 0, vmax = 0;
    for (std::size_t i = 0; i < ga.n_free; ++i) {
      worst = std::max({worst, std::abs(gb.vx[i] - ga.vx[i]), std::abs(gb.vy[i] - ga.vy[i]),
                        std::abs(gb.w[i] - ga.w[i])});
      vmax = std::max({vmax, std::abs(ga.vx[i]), std::abs(ga.vy[i]), std::abs(ga.w[i])});
    }
    EXPECT_LT(worst, 1e-12 * vmax) << to_string(integ);
  }
}

} // namespace
