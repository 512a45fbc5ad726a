// Regression: the forces and torques of a fixed random polydisperse cluster (50 free grains, 6
// wall grains, 59 contacts, about half of them sliding) match the stored reference of
// tests/data/regression_packing.txt, whatever the order in which grains are stored and pairs are
// visited. The reference was computed once by tests/data/gen_regression.cpp, a brute-force
// evaluation of the SPEC law written independently of World.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

#include "sim/annulus.hpp"
#include "test_util.hpp"

using namespace couette;

namespace {

struct Reference {
  Material mat;
  struct Grain {
    int wall;
    double x, y, r, vx, vy, w;
  };
  std::vector<Grain> grains;
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> ut; // by (smaller id, larger id)
  struct Force {
    double fx, fy, tq, scale_f, scale_t;
  };
  std::vector<Force> forces;
};

Reference load() {
  std::ifstream in(std::string(COUETTE_TEST_DATA) + "/regression_packing.txt");
  EXPECT_TRUE(in) << "cannot open the regression data";
  Reference ref;
  std::string line, word;
  std::getline(in, line); // comment
  std::size_t n;
  in >> word >> ref.mat.mu >> ref.mat.e >> ref.mat.kt_over_kn >> ref.mat.kappa;
  in >> word >> n;
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t id;
    Reference::Grain g;
    in >> id >> g.wall >> g.x >> g.y >> g.r >> g.vx >> g.vy >> g.w;
    EXPECT_EQ(id, k);
    ref.grains.push_back(g);
  }
  std::size_t nc;
  in >> word >> nc;
  for (std::size_t k = 0; k < nc; ++k) {
    std::uint32_t i, j;
    double u;
    in >> i >> j >> u;
    ref.ut[{i, j}] = u;
  }
  in >> word >> n;
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t id;
    Reference::Force f;
    in >> id >> f.fx >> f.fy >> f.tq >> f.scale_f >> f.scale_t;
    ref.forces.push_back(f);
  }
  EXPECT_TRUE(in) << "truncated regression data";
  return ref;
}

// Builds the cluster with its grains stored in the order `order` (free grains first, as World
// requires), ids kept, the contact histories set from the reference, and evaluates the forces
// at that state (compute_forces without advancing the history).
World evaluate(const Reference& ref, const std::vector<std::uint32_t>& order, int sort_every,
               bool reverse_pairs) {
  Grains g;
  for (std::uint32_t id : order) {
    const auto& s = ref.grains[id];
    const std::size_t i = g.add(s.x, s.y, s.r, s.wall ? GrainKind::InnerWall : GrainKind::Free);
    g.vx[i] = s.vx;
    g.vy[i] = s.vy;
    g.w[i] = s.w;
    g.id[i] = id;
  }
  WorldConfig cfg;
  cfg.material = ref.mat;
  cfg.sort_every = sort_every;
  World w(std::move(g), Domain{}, cfg);
  if (sort_every > 0) {
    // Renumbering happens at rebuilds after the first: force one (before any history is set).
    w.invalidate();
    w.compute_forces(false);
  }
  const auto& id = w.grains().id;
  std::size_t set = 0;
  for (Pair& p : w.pairs_mut()) {
    const auto it = ref.ut.find({std::min(id[p.i], id[p.j]), std::max(id[p.i], id[p.j])});
    if (it == ref.ut.end()) continue;
    p.touching = true;
    p.ut = it->second; // ut is the same whichever grain of the pair is i (ARCHITECTURE)
    ++set;
  }
  EXPECT_EQ(set, ref.ut.size()) << "a reference contact is not in the neighbour list";
  if (reverse_pairs) {
    // Visit the pairs backwards, each with its two grains swapped.
    auto& pairs = w.pairs_mut();
    std::reverse(pairs.begin(), pairs.end());
    for (Pair& p : pairs) std::swap(p.i, p.j);
  }
  w.compute_forces(false);
  return w;
}

// 1e-12 of the sum of the magnitudes of the contact forces (torques) acting on the grain: the
// reference and World add the same terms in different orders and with differently arranged
// expressions, which moves a sum by a few ulps of its largest terms, not of its (possibly much
// smaller, cancelling) total.
void expect_matches(const Reference& ref, const World& w, const std::string& what) {
  const Grains& g = w.grains();
  ASSERT_EQ(g.size(), ref.forces.size());
  std::size_t contacts = 0;
  for (const Pair& p : w.pairs()) contacts += p.touching;
  EXPECT_EQ(contacts, ref.ut.size()) << what;
  double worst = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto& f = ref.forces[g.id[i]];
    const double tol_f = 1e-12 * f.scale_f, tol_t = 1e-12 * f.scale_t;
    EXPECT_NEAR(g.fx[i], f.fx, tol_f) << what << ": grain " << g.id[i];
    EXPECT_NEAR(g.fy[i], f.fy, tol_f) << what << ": grain " << g.id[i];
    EXPECT_NEAR(g.tq[i], f.tq, tol_t) << what << ": grain " << g.id[i];
    if (f.scale_f > 0)
      worst = std::max(
          {worst, std::fabs(g.fx[i] - f.fx) / f.scale_f, std::fabs(g.fy[i] - f.fy) / f.scale_f});
    if (f.scale_t > 0) worst = std::max(worst, std::fabs(g.tq[i] - f.tq) / f.scale_t);
  }
  std::printf("%s: largest deviation %.1e of the force scale\n", what.c_str(), worst);
}

TEST(Regression, ClusterForcesMatchStoredReferenceInAnyOrder) {
  const Reference ref = load();
  ASSERT_EQ(ref.grains.size(), 56u);
  ASSERT_GE(ref.ut.size(), 50u);
  std::size_t sliding_expected = 0;
  std::vector<std::uint32_t> free_ids, wall_ids;
  for (std::uint32_t k = 0; k < ref.grains.size(); ++k)
    (ref.grains[k].wall ? wall_ids : free_ids).push_back(k);
  auto cat = [](std::vector<std::uint32_t> a, const std::vector<std::uint32_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  {
    World w = evaluate(ref, cat(free_ids, wall_ids), 0, false);
    for (const Pair& p : w.pairs()) sliding_expected += p.touching && p.sliding;
    EXPECT_GT(sliding_expected, 10u); // both branches of the Coulomb cap are exercised
    EXPECT_LT(sliding_expected, ref.ut.size() - 10);
    expect_matches(ref, w, "file order");
  }
  {
    auto f = free_ids, wl = wall_ids;
    std::reverse(f.begin(), f.end());
    std::reverse(wl.begin(), wl.end());
    expect_matches(ref, evaluate(ref, cat(f, wl), 0, false), "grains reversed");
  }
  {
    std::mt19937_64 rng(5);
    auto f = free_ids, wl = wall_ids;
    std::shuffle(f.begin(), f.end(), rng);
    std::shuffle(wl.begin(), wl.end(), rng);
    expect_matches(ref, evaluate(ref, cat(f, wl), 0, false), "grains shuffled");
    const World sorted = evaluate(ref, cat(f, wl), 1, false);
    std::size_t moved = 0;
    for (std::size_t i = 0; i < f.size(); ++i) moved += sorted.grains().id[i] != f[i];
    EXPECT_GT(moved, 0u); // the cell sort did renumber
    expect_matches(ref, sorted, "grains shuffled, then sorted along the cells");
    expect_matches(ref, evaluate(ref, cat(f, wl), 0, true),
                   "grains shuffled, pairs reversed and swapped");
  }
  expect_matches(ref, evaluate(ref, cat(free_ids, wall_ids), 0, true),
                 "pairs reversed and swapped");
}

// compute_forces(false) is the measurement call (tests, profiles, the renderer): it must leave
// the dynamics unchanged. A frictional box stepped with a measurement between every two steps
// must follow, bit for bit, the same box stepped alone.
TEST(Regression, MeasuringForcesLeavesTheDynamicsUnchanged) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    BoxSpec b;
    b.n = 100;
    b.phi = 0.6;
    b.spin = 1;
    Domain dom;
    dom.kind = Domain::Kind::PeriodicBox;
    Grains g = box_grains(b, dom.Lx, dom.Ly);
    WorldConfig cfg;
    cfg.integrator = integ;
    World plain(g, dom, cfg), measured(g, dom, cfg);
    for (int k = 0; k < 3000; ++k) {
      plain.step();
      measured.step();
      measured.compute_forces(false);
    }
    std::size_t differ = 0;
    for (std::size_t i = 0; i < plain.grains().size(); ++i)
      differ += plain.grains().x[i] != measured.grains().x[i] ||
                plain.grains().w[i] != measured.grains().w[i];
    EXPECT_EQ(differ, 0u) << to_string(integ) << ": the measurement changed the trajectory of "
                          << differ << " grains";
  }
}

// The same contract with walls: the outer wall under pressure control reads sigma_rr(Ro) and
// its dashpot sensitivity from the step's own evaluation (Gear's predicted state). A
// measurement at the corrected state must not replace them, or the wall, and through it every
// grain, drifts off the unmeasured trajectory. The cell is compressed (wall on its grains) and
// sheared with friction, so both the wall control and the tangential history are exercised.
TEST(Regression, MeasuringForcesLeavesTheWalledDynamicsUnchanged) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    AnnulusSpec a;
    a.Ri = 8;
    a.sector = 0.25;
    a.n = 120;
    a.Ro_over_Ri = 2.0; // the deposit reaches about 2.2 Ri: the outer ring starts just outside it
    WorldConfig cfg;
    cfg.integrator = integ;
    World plain = build_annulus(a, cfg);
    plain.walls_mut().P = 5; // a strong push: the wall reaches the grains within the run
    plain.walls_mut().Omega = 0.1;
    World measured = plain;
    std::size_t wall_contacts = 0;
    for (int k = 0; k < 4000; ++k) {
      plain.step();
      measured.step();
      measured.compute_forces(false);
    }
    for (const Pair& p : plain.pairs())
      wall_contacts += p.touching && plain.grains().kind[p.j] == GrainKind::OuterWall;
    EXPECT_GT(wall_contacts, 0u) << "the outer wall never touched a grain: the test checks nothing";
    EXPECT_EQ(plain.walls().Ro, measured.walls().Ro) << to_string(integ);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < plain.grains().size(); ++i)
      differ += plain.grains().x[i] != measured.grains().x[i] ||
                plain.grains().w[i] != measured.grains().w[i];
    EXPECT_EQ(differ, 0u) << to_string(integ) << ": the measurement changed the trajectory of "
                          << differ << " grains";
  }
}

} // namespace
