// The wall's structure (sim/structure, sim/layer_map): layer bands, |psi_6| of contact
// neighbours on crystals of known order, the layer map's normalisation and co-rotation, the
// slip of a first layer in known motion, trails in the wall's frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/annulus.hpp"
#include "sim/layer_map.hpp"
#include "sim/scene.hpp"
#include "sim/structure.hpp"
#include "tests/snapshot_fixtures.hpp"

using namespace couette;

namespace {

// A diameter-1 grain at (x, y).
void add(Snapshot& s, double x, double y, GrainKind k = GrainKind::Free) {
  fixtures::add_grain(s, x, y, 0.5, k);
}

// A centre grain with `n` contact neighbours at angles phase + 2 pi k / n.
Snapshot star(int n, double phase) {
  Snapshot s;
  fixtures::add_star(s, 0, 0, n, phase);
  return s;
}

Scene small_cell() {
  Scene s = default_scene();
  s.set("scene.type=couette");
  s.set("cell.Ri=8");
  s.set("cell.n=120");
  return s;
}

} // namespace

TEST(Structure, LayerBandsStartAtTheWallSurface) {
  // Wall grains centred on Ri with diameter ~1: the surface at Ri + 1/2, bands of one d.
  EXPECT_EQ(layer_index(0.2), 1); // sunk between wall grains
  EXPECT_EQ(layer_index(1.0), 1); // touching the wall grains
  EXPECT_EQ(layer_index(1.49), 1);
  EXPECT_EQ(layer_index(1.5), 2);
  EXPECT_EQ(layer_index(2.9), 3);
  EXPECT_EQ(layer_index(8.6), 9);
}

TEST(Structure, Psi6IsOneOnAHexagonalCrystalAndZeroOnASquareOne) {
  // Exact up to float rounding of the positions (1e-6 relative): 1e-5.
  for (double phase : {0.0, 0.3, 1.234}) {
    Snapshot hex = star(6, phase);
    fill_structure(hex);
    EXPECT_NEAR(hex.order[0], 1.0, 1e-5) << "hexagonal, rotated by " << phase;
    Snapshot sq = star(4, phase);
    fill_structure(sq);
    // exp(6 i k pi/2) = (-1)^k: the four bonds cancel.
    EXPECT_NEAR(sq.order[0], 0.0, 1e-5) << "square, rotated by " << phase;
    // Each outer grain has one contact: a rattler, order undefined.
    EXPECT_EQ(hex.order[1], -1.0f);
  }
  // A grain with two bonds 60 degrees apart is hexagonal locally (1); 90 degrees apart: |1 + e^{i 3 pi}|/2 = 0.
  Snapshot two;
  add(two, 0, 0);
  add(two, 1, 0);
  add(two, 0.5, std::sqrt(3.0) / 2);
  add(two, 0, 1);
  fixtures::bond(two, 0, 1);
  fixtures::bond(two, 0, 2);
  fill_structure(two);
  EXPECT_NEAR(two.order[0], 1.0, 1e-5);
  two.contacts.pop_back();
  fixtures::bond(two, 0, 3);
  fill_structure(two);
  EXPECT_NEAR(two.order[0], 0.0, 1e-5);
}

TEST(Structure, LayersOfAnAnnularSnapshot) {
  Snapshot s;
  s.annular = true;
  s.Ri = 25;
  add(s, 25, 0, GrainKind::InnerWall);
  for (double rr : {1.0, 2.0, 3.1, 9.0}) add(s, 0, 25 + rr);
  fill_structure(s);
  EXPECT_EQ(s.layer[0], 0); // wall grains have no layer
  EXPECT_EQ(s.layer[1], 1);
  EXPECT_EQ(s.layer[2], 2);
  EXPECT_EQ(s.layer[3], 3);
  EXPECT_EQ(s.layer[4], 9);
}

TEST(LayerMap, DensityIntegratesToTheGrainsInRangeAndCoRotates) {
  World w = build_annulus(small_cell());
  LayerMapOptions o;
  LayerMap m(w, o);
  m.sample(w);
  m.sample(w);
  const SnapshotLayerMap s = m.snapshot();
  ASSERT_EQ(s.samples, 2);
  int in_range = 0;
  for (std::size_t i = 0; i < w.grains().size(); ++i) {
    const double rr = std::hypot(w.grains().x[i], w.grains().y[i]) - w.walls().Ri;
    if (rr >= s.r_min && rr < s.r_max) ++in_range;
  }
  ASSERT_GT(in_range, 10);
  // Sum of density x bin area is the number of centres per sample, exactly (up to the float
  // density and the sum: 1e-4 relative).
  const double Ri = w.walls().Ri, ds = s.s_max / s.n_s, dr = (s.r_max - s.r_min) / s.n_r;
  double total = 0;
  for (int ir = 0; ir < s.n_r; ++ir)
    for (int is = 0; is < s.n_s; ++is)
      total +=
          s.density[std::size_t(ir) * s.n_s + is] * ds / Ri * (Ri + s.r_min + (ir + 0.5) * dr) * dr;
  EXPECT_NEAR(total, in_range, 1e-4 * in_range);

  // Rotating everything with the wall leaves the map in the wall's frame unchanged.
  World r = w;
  const double a = 0.37 * w.domain().theta;
  Grains& g = r.grains_mut();
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double x = g.x[i], y = g.y[i];
    g.x[i] = std::cos(a) * x - std::sin(a) * y;
    g.y[i] = std::sin(a) * x + std::cos(a) * y;
  }
  r.walls_mut().inner_angle += a;
  LayerMap m2(r, o);
  m2.sample(r);
  m2.sample(r);
  const SnapshotLayerMap s2 = m2.snapshot();
  int differ = 0;
  for (std::size_t k = 0; k < s.density.size(); ++k) differ += s.density[k] != s2.density[k];
  // A centre on a bin edge may round to the neighbouring bin after the rotation: a few, no more.
  EXPECT_LE(differ, 4);
  // The CSV has a header and one row per bin.
  const std::string csv = m.to_csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "s,r_minus_Ri,density");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + s.n_s * s.n_r);
}

TEST(WallSlip, FirstLayerInRigidRotationWithTheWallHasNoSlip) {
  World w = build_annulus(small_cell());
  Walls& wl = w.walls_mut();
  wl.Omega = 0.1;
  Grains& g = w.grains_mut();
  int first = 0;
  for (std::size_t i = 0; i < g.n_free; ++i) {
    // Put every grain in rigid rotation at Omega, spinning at Omega: v = Omega e_z x r.
    g.vx[i] = -wl.Omega * g.y[i];
    g.vy[i] = wl.Omega * g.x[i];
    g.w[i] = wl.Omega;
    first += layer_index(std::hypot(g.x[i], g.y[i]) - wl.Ri) == 1;
  }
  ASSERT_GT(first, 0) << "the deposit must reach the first layer";
  WallSlip s;
  s.sample(w);
  EXPECT_EQ(s.samples(), 1);
  // v_theta = Omega r with r in [Ri + 0.5, Ri + 1.5) of the first layer: V+/V between those ratios.
  EXPECT_GE(s.v_ratio(), (wl.Ri + 0.5) / wl.Ri - 1e-12);
  EXPECT_LT(s.v_ratio(), (wl.Ri + 1.5) / wl.Ri);
  EXPECT_NEAR(s.spin(), wl.Omega, 1e-12);
  EXPECT_EQ(s.wall_spin(), wl.Omega);
  // At rest: no velocity, no spin.
  for (std::size_t i = 0; i < g.n_free; ++i) g.vx[i] = g.vy[i] = g.w[i] = 0;
  WallSlip r;
  r.sample(w);
  EXPECT_EQ(r.v_ratio(), 0.0);
  EXPECT_EQ(r.spin(), 0.0);
}

TEST(Trails, AGrainStuckToTheWallLeavesADotAndAStillOneALine) {
  World w = build_annulus(small_cell());
  Trails t(3, 3.0, 0.05);
  // The wall turns; grains stay where they are: in the wall's frame every first-layer grain
  // moves backwards by the wall travel.
  const double Ri = w.walls().Ri;
  for (int k = 0; k <= 20; ++k) {
    w.walls_mut().inner_angle = 0.1 * k / Ri; // travel 0.1 per sample
    t.after_step(w);
  }
  Snapshot s;
  t.fill(s, w);
  ASSERT_FALSE(s.trails.empty());
  std::size_t whole = 0;
  for (const SnapshotTrail& tr : s.trails) {
    ASSERT_GE(tr.x.size(), 2u);
    EXPECT_LE(tr.layer, 3);
    if (tr.x.size() != 21) continue; // cut where the grain crossed the periodic seam
    ++whole;
    // Drawn at the wall's present angle, the newest point is the grain where it is now, and
    // the path (length = travel kept, 2.0 here, arc at Ri scaled by r/Ri) runs ahead of it.
    const double r = std::hypot(tr.x.back(), tr.y.back());
    const double len = std::hypot(tr.x.front() - tr.x.back(), tr.y.front() - tr.y.back());
    EXPECT_NEAR(len, 2.0 * r / Ri, 0.01 * 2.0 * r / Ri); // chord of an arc of 0.25 rad: 0.3 % short
  }
  EXPECT_GT(whole, s.trails.size() / 2);
}

// The co-rotating angle is kept modulo the sector; once the wall has turned by more than a
// sector the trails must still be drawn on their grains, not whole sectors ahead of them (they
// were, outside the cell).
TEST(Trails, DrawnOnTheirGrainsAfterTheWallTurnedSeveralSectors) {
  World w = build_annulus(small_cell());
  const double Theta = w.domain().sector_angle();
  Trails t(3, 3.0, 0.05);
  const double start = 2.3 * Theta, Ri = w.walls().Ri;
  for (int k = 0; k <= 10; ++k) {
    w.walls_mut().inner_angle = start + 0.1 * k / Ri;
    t.after_step(w);
  }
  Snapshot s;
  t.fill(s, w);
  ASSERT_FALSE(s.trails.empty());
  const Grains& g = w.grains();
  for (const SnapshotTrail& tr : s.trails) {
    const auto it = std::find(g.id.begin(), g.id.end(), tr.id);
    ASSERT_NE(it, g.id.end());
    const std::size_t i = std::size_t(it - g.id.begin());
    // The grains stood still and the last sample is of the present state: the newest point is
    // the grain's centre up to the float positions of the trail (1e-4 at r ~ 10).
    EXPECT_NEAR(tr.x.back(), g.x[i], 1e-4) << "grain " << tr.id;
    EXPECT_NEAR(tr.y.back(), g.y[i], 1e-4) << "grain " << tr.id;
  }
}
