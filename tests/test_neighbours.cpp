// Neighbour search: the cell-list Verlet list holds exactly the pairs a brute-force search over
// all pairs and all periodic images finds within r_i + r_j + skin when it is built, and every
// pair in contact at every step between builds; contact histories survive rebuilds, periodic
// wraps and renumbering. Open plane, periodic box, periodic sectors (Theta = 2 pi/4, 2 pi/24, and
// the whole ring 2 pi) on random polydisperse packings.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "test_util.hpp"

using namespace couette;

namespace {

using Key = std::tuple<std::uint32_t, std::uint32_t, int>; // i < j, image of j

// All (i, j, image) with i < j (i free; wall-wall pairs excluded) and |x_i - image(x_j)| < r_i +
// r_j + pad, computed the way the cell list computes its test (same expression, same rounding).
std::set<Key> brute_force(const World& w, double pad) {
  const Grains& g = w.grains();
  const auto& images = w.images();
  std::set<Key> out;
  for (std::uint32_t i = 0; i < g.n_free; ++i)
    for (std::uint32_t j = i + 1; j < g.size(); ++j)
      for (std::size_t k = 0; k < images.size(); ++k) {
        double xj = g.x[j], yj = g.y[j];
        if (k) images[k].apply(xj, yj);
        const double dx = xj - g.x[i], dy = yj - g.y[i], rc = g.r[i] + g.r[j] + pad;
        if (dx * dx + dy * dy < rc * rc) out.emplace(i, j, static_cast<int>(k));
      }
  return out;
}

std::set<Key> listed(const World& w) {
  std::set<Key> out;
  for (const Pair& p : w.pairs()) {
    EXPECT_LT(p.i, p.j);
    EXPECT_TRUE(out.emplace(p.i, p.j, p.image).second)
        << "pair listed twice: " << p.i << " " << p.j;
  }
  return out;
}

struct Stats {
  int rebuilds_checked = 0, steps_checked = 0, wraps = 0, seam_pairs = 0;
  std::set<double> skins; // of the lists checked
};

// Runs `steps` Verlet steps (its corrector leaves positions as the build saw them). At each
// rebuild: list == brute force at r_i + r_j + skin. Every 10 steps and at each rebuild: every
// pair in contact (distance < r_i + r_j) is listed. Every 100 steps a forced rebuild (with
// wrapping and renumbering) must also match, and keep the tangential history of every contact.
Stats check_run(World& w, int steps) {
  Stats s;
  // The skin of the list now (an adaptive skin changes at rebuilds).
  auto skin_now = [&] { return w.config().skin * w.mean_diameter(); };
  std::uint64_t rebuilds = w.rebuilds();
  EXPECT_EQ(listed(w), brute_force(w, skin_now())) << "at construction";
  std::vector<double> last_x(w.grains().size()), last_y(w.grains().size());
  auto track = [&] { // positions by stable id: a jump of more than a diameter is a periodic wrap
    const Grains& g = w.grains();
    for (std::size_t i = 0; i < g.size(); ++i) {
      s.wraps += std::hypot(g.x[i] - last_x[g.id[i]], g.y[i] - last_y[g.id[i]]) > 1.0;
      last_x[g.id[i]] = g.x[i];
      last_y[g.id[i]] = g.y[i];
    }
  };
  track();
  s.wraps = 0;
  for (int k = 0; k < steps; ++k) {
    w.step();
    track();
    for (const Pair& p : w.pairs()) s.seam_pairs += p.image != 0 && p.touching;
    const bool rebuilt = w.rebuilds() != rebuilds;
    rebuilds = w.rebuilds();
    if (rebuilt) {
      ++s.rebuilds_checked;
      s.skins.insert(w.config().skin);
      const auto got = listed(w), want = brute_force(w, skin_now());
      EXPECT_EQ(got, want) << "step " << k << ": " << got.size() << " listed, " << want.size()
                           << " by brute force";
    }
    if (rebuilt || k % 10 == 0) {
      ++s.steps_checked;
      const auto all = listed(w);
      for (const Key& c : brute_force(w, 0.0))
        EXPECT_TRUE(all.count(c)) << "contact missing at step " << k;
    }
    if (k % 100 == 50) {
      // History by stable identity, then a rebuild at the same state (a measurement: it must
      // not touch the history either).
      std::map<std::pair<std::uint32_t, std::uint32_t>, double> before;
      const auto& id = w.grains().id;
      for (const Pair& p : w.pairs())
        if (p.touching) before[{std::min(id[p.i], id[p.j]), std::max(id[p.i], id[p.j])}] = p.ut;
      w.invalidate();
      w.compute_forces(false);
      rebuilds = w.rebuilds();
      track();
      ++s.rebuilds_checked;
      EXPECT_EQ(listed(w), brute_force(w, skin_now())) << "forced rebuild at step " << k;
      std::size_t seen = 0;
      for (const Pair& p : w.pairs()) {
        if (!p.touching) continue;
        const auto it = before.find({std::min(id[p.i], id[p.j]), std::max(id[p.i], id[p.j])});
        if (it == before.end()) continue;
        ++seen;
        // Same contact, same state: ut copied bit for bit.
        EXPECT_EQ(p.ut, it->second) << "step " << k;
      }
      EXPECT_EQ(seen, before.size()) << "a contact was lost by a rebuild at step " << k;
    }
  }
  return s;
}

WorldConfig config() {
  WorldConfig cfg;
  cfg.integrator = Integrator::Verlet;
  cfg.material.e = 0.5;
  cfg.material.mu = 0.4; // so that contacts carry a history to keep
  cfg.skin = 0.1;        // small: rebuilds every few tens of steps
  cfg.sort_every = 3;    // renumber often
  return cfg;
}

// Polydisperse grains on polar rows in the annulus Ri < r < Ri + 10 of the sector [0, Theta),
// clear of each other and of the seam (spacing 1.3 d, rows 1.25 d apart), with random
// velocities of rms 1 plus a rotation at v_theta = 4 at Ri, which drives them across the seam.
Grains annulus_grains(double theta, double Ri, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  Grains g;
  const double Omega = 4.0 / Ri;
  for (int row = 0; row < 8; ++row) {
    const double r = Ri + (row + 0.5) * 1.25;
    const int m = static_cast<int>(r * theta / 1.3);
    for (int k = 0; k < m; ++k) {
      const double a = (k + 0.5) * theta / m;
      const std::size_t i =
          g.add(r * std::cos(a), r * std::sin(a), 0.5 * random_diameter(rng, 0.8, 1.2));
      g.vx[i] = gauss(rng) / std::sqrt(2.0) - Omega * g.y[i];
      g.vy[i] = gauss(rng) / std::sqrt(2.0) + Omega * g.x[i];
    }
  }
  return g;
}

TEST(Neighbours, OpenPlaneMatchesBruteForceAcrossRebuilds) {
  BoxSpec b;
  b.n = 200;
  b.speed = 2;
  b.seed = 3;
  double Lx, Ly;
  World w(box_grains(b, Lx, Ly), Domain{}, config());
  const auto s = check_run(w, 1500);
  EXPECT_GE(s.rebuilds_checked, 20);
  std::printf("open: %d rebuilds and %d steps checked\n", s.rebuilds_checked, s.steps_checked);
}

World periodic_box(const BoxSpec& b) {
  Domain dom;
  dom.kind = Domain::Kind::PeriodicBox;
  Grains g = box_grains(b, dom.Lx, dom.Ly);
  return World(std::move(g), dom, config());
}

// 200 grains moving at speed 2 in the periodic box: wraps and seam contacts within 1500 steps.
World moving_periodic_box() {
  BoxSpec b;
  b.n = 200;
  b.speed = 2;
  b.seed = 4;
  return periodic_box(b);
}

TEST(Neighbours, PeriodicBoxMatchesBruteForceAcrossRebuilds) {
  World w = moving_periodic_box();
  const auto s = check_run(w, 1500);
  EXPECT_GE(s.rebuilds_checked, 20);
  EXPECT_GE(s.wraps, 5);       // grains did cross the box edges
  EXPECT_GE(s.seam_pairs, 20); // and touched across them
  std::printf("box: %d rebuilds, %d steps checked, %d wraps, %d seam contact-steps\n",
              s.rebuilds_checked, s.steps_checked, s.wraps, s.seam_pairs);
}

// The adaptive skin (World::set_adaptive_skin): each list is still exactly the brute force's at
// its own skin, and no contact is missed between rebuilds, while the skin moves.
TEST(Neighbours, AdaptiveSkinListMatchesBruteForceAtEachChosenSkin) {
  World w = moving_periodic_box();
  w.set_adaptive_skin(true);
  const auto s = check_run(w, 1500);
  EXPECT_GE(s.rebuilds_checked, 20);
  EXPECT_GE(s.skins.size(), 2u) << "the skin never moved from " << *s.skins.begin();
  for (double sk : s.skins) {
    EXPECT_GE(sk, 0.05);
    EXPECT_LE(sk, 0.6);
  }
}

// Grains drifting at one velocity, out of contact (a dilute lattice), move exactly u d per step:
// the chosen skin follows the cost model's least cost, which grows as sqrt(u), and is the same
// at every rebuild once measured. A world at rest between forced rebuilds takes the smallest.
TEST(Neighbours, AdaptiveSkinFollowsTheSquareRootOfTheDisplacementPerStep) {
  auto skin_at = [](double u) {
    BoxSpec b;
    b.n = 100;
    b.phi = 0.05;
    b.speed = 0;
    World w = periodic_box(b);
    const double v = u * w.mean_diameter() / w.dt();
    Grains& gm = w.grains_mut();
    for (std::size_t i = 0; i < gm.n_free; ++i) {
      gm.vx[i] = 0.6 * v;
      gm.vy[i] = 0.8 * v;
    }
    w.invalidate();
    w.set_adaptive_skin(true);
    std::vector<double> seen;
    std::uint64_t r = w.rebuilds();
    while (seen.size() < 6) {
      w.step();
      if (w.rebuilds() != r) seen.push_back(w.config().skin);
      r = w.rebuilds();
    }
    EXPECT_EQ(w.contact_count(), 0u);
    // The first list of a world keeps its skin; then each rebuild measures u (to the rounding
    // of positions summed over the steps).
    EXPECT_EQ(seen[0], 0.1);
    for (std::size_t k = 2; k < seen.size(); ++k) EXPECT_NEAR(seen[k], seen[1], 1e-9 * seen[1]);
    return seen.back();
  };
  const double s1 = skin_at(0.0015), s4 = skin_at(0.006);
  EXPECT_GT(s1, 0.05);
  EXPECT_LT(s4, 0.6);
  EXPECT_NEAR(s4 / s1, 2.0, 1e-6) << "skins " << s1 << " and " << s4;

  BoxSpec b;
  b.n = 100;
  b.phi = 0.05;
  b.speed = 0;
  World rest = periodic_box(b);
  rest.set_adaptive_skin(true);
  rest.run(10);
  rest.invalidate();
  rest.run(1);
  EXPECT_EQ(rest.config().skin, 0.05) << "nothing moved: the smallest skin";
}

class SectorNeighbours : public ::testing::TestWithParam<std::pair<int, double>> {};

TEST_P(SectorNeighbours, MatchesBruteForceAcrossRebuildsAndWraps) {
  const auto [N, Ri] = GetParam();
  Domain dom;
  dom.kind = Domain::Kind::Sector;
  dom.theta = 2 * std::numbers::pi / N;
  World w(annulus_grains(dom.theta, Ri, 5 + N), dom, config());
  ASSERT_GE(w.grains().n_free, 40u);
  const auto s = check_run(w, 1500);
  EXPECT_GE(s.rebuilds_checked, 20);
  if (N > 1) {
    EXPECT_GE(s.wraps, 5);       // grains did cross the seam
    EXPECT_GE(s.seam_pairs, 20); // and touched across it
  }
  std::printf(
      "sector 2pi/%d, %zu grains: %d rebuilds, %d steps checked, %d wraps, %d seam contact-steps\n",
      N, w.grains().n_free, s.rebuilds_checked, s.steps_checked, s.wraps, s.seam_pairs);
}

INSTANTIATE_TEST_SUITE_P(Sectors, SectorNeighbours,
                         ::testing::Values(std::pair{4, 10.0}, std::pair{24, 25.0},
                                           std::pair{1, 8.0}),
                         [](const auto& info) {
                           return "theta_2pi_over_" + std::to_string(info.param.first);
                         });

// box_grains promises an overlap-free placement up to phi ~ 0.6, periodic images included.
TEST(BoxGrains, NoInitialOverlapUpToPhi06) {
  for (std::size_t n : {20u, 80u, 301u, 1000u})
    for (double phi : {0.3, 0.5, 0.6}) {
      BoxSpec b;
      b.n = n;
      b.phi = phi;
      Domain dom;
      dom.kind = Domain::Kind::PeriodicBox;
      Grains g = box_grains(b, dom.Lx, dom.Ly);
      ASSERT_EQ(g.size(), n);
      double area = 0;
      for (std::size_t i = 0; i < n; ++i) {
        area += std::numbers::pi * g.r[i] * g.r[i];
        EXPECT_TRUE(g.x[i] >= 0 && g.x[i] < dom.Lx && g.y[i] >= 0 && g.y[i] < dom.Ly);
      }
      EXPECT_NEAR(area / (dom.Lx * dom.Ly), phi, 1e-12);
      World w(std::move(g), dom, WorldConfig{});
      EXPECT_TRUE(brute_force(w, 0.0).empty()) << "n=" << n << " phi=" << phi;
    }
}

} // namespace

// Two diameter-1 grains on the circle r = R of a sector of angle theta, at angles a0 and a1,
// the first moving outward and spinning so that their contacts build a tangential history,
// after 20 steps.
static World two_grains_on_arc(double R, double theta, double a0, double a1) {
  Domain dom;
  dom.kind = Domain::Kind::Sector;
  dom.theta = theta;
  Grains g;
  g.add(R * std::cos(a0), R * std::sin(a0), 0.5);
  g.add(R * std::cos(a1), R * std::sin(a1), 0.5);
  g.vx[0] = 0.05 * std::cos(a0); // outward
  g.vy[0] = 0.05 * std::sin(a0);
  g.w[0] = 0.2;
  WorldConfig cfg = config();
  cfg.sort_every = 0;
  World w(std::move(g), dom, cfg);
  for (int k = 0; k < 20; ++k) w.step();
  return w;
}

// A sector narrower than two diameters: grain 0 touches grain 1 directly and, across the seam,
// its image as well: two contacts of the same two grains, told apart by the image only. Grain 0
// moves radially and spins, so the two contacts' tangential displacements differ (the normals
// are opposite). A rebuild at the same state must give each contact its own history back (a
// match on the partner alone copied the first one's onto both).
TEST(Neighbours, NarrowSectorKeepsEachImagesHistory) {
  const double R = 20, arc = 1.96; // the sector's width at R, in diameters (d = 1)
  const double theta = arc / R;
  const double a0 = 0.25 * theta, a1 = a0 + 0.5 * theta; // 0.98 apart both ways
  World w = two_grains_on_arc(R, theta, a0, a1);
  std::map<int, double> before; // image -> ut
  for (const Pair& p : w.pairs())
    if (p.touching) before[p.image] = p.ut;
  ASSERT_EQ(before.size(), 2u) << "the two grains should touch directly and through the seam";
  ASSERT_NE(before.begin()->second, std::next(before.begin())->second);
  w.invalidate();
  w.compute_forces(false); // a rebuild at the same state
  std::map<int, double> after;
  for (const Pair& p : w.pairs())
    if (p.touching) after[p.image] = p.ut;
  EXPECT_EQ(after, before);
}

// A contact across the seam keeps its history when a rebuild wraps one of its grains across
// the seam: the pair's image changes (here from the seam's image to none), the contact does not.
TEST(Neighbours, SeamContactKeepsItsHistoryWhenAGrainWraps) {
  const double R = 20, Theta = std::numbers::pi / 2;
  const double a0 = 0.2 / R, a1 = Theta - 0.78 / R; // 0.98 apart across the seam
  World w = two_grains_on_arc(R, Theta, a0, a1);
  ASSERT_EQ(w.pairs().size(), 1u);
  const Pair p0 = w.pairs()[0];
  ASSERT_TRUE(p0.touching);
  ASSERT_NE(p0.image, 0);
  ASSERT_NE(p0.ut, 0.0);
  // Turn both grains by -0.3 / R: grain 0 leaves the sector below 0, the contact is unchanged.
  Grains& gm = w.grains_mut();
  const double c = std::cos(-0.3 / R), s = std::sin(-0.3 / R);
  for (std::size_t i = 0; i < 2; ++i) {
    const double x = gm.x[i], y = gm.y[i], vx = gm.vx[i], vy = gm.vy[i];
    gm.x[i] = c * x - s * y;
    gm.y[i] = s * x + c * y;
    gm.vx[i] = c * vx - s * vy;
    gm.vy[i] = s * vx + c * vy;
  }
  w.invalidate();
  w.compute_forces(false); // the rebuild wraps grain 0 to just below Theta
  ASSERT_GT(std::atan2(w.grains().y[0], w.grains().x[0]), Theta / 2) << "grain 0 did not wrap";
  ASSERT_EQ(w.pairs().size(), 1u);
  const Pair& p1 = w.pairs()[0];
  EXPECT_EQ(p1.image, 0);
  EXPECT_TRUE(p1.touching);
  EXPECT_EQ(p1.ut, p0.ut);
}
