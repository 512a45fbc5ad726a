// Tangential frame: a loaded pair in sticking contact, carried through a rigid rotation of 360
// degrees, keeps its tangential force and stays sticking. Each step the test sets the exact rigid
// motion (positions, velocities Omega x r and spins Omega) and lets World advance the contact
// (compute_forces with history): the relative velocity of the two contact points, with lever arms
// r - h/2 that add up to the distance of the centres, vanishes, so ut must not move. With lever
// arms r instead, the contact would slip by Omega h per unit time, 2 pi h = 0.06 over the turn:
// ten times the preload, through the Coulomb cap.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.hpp"

using namespace couette;

namespace {

struct Result {
  double ft0 = 0, max_rel_change = 0;
  int sliding_steps = 0, steps = 0, image_changes = 0;
};

// Grains of radii 0.5 and 0.6 overlapping by h0 = 0.01, centred about (cx, cy); the pair turns
// by 2 pi about (px, py) in `steps` steps.
Result rotate_pair(Domain dom, double cx, double cy, double px, double py, int steps) {
  WorldConfig cfg;    // SPEC material: mu = 0.4, kt = kn / 2
  cfg.sort_every = 1; // renumber at every rebuild too
  const double r0 = 0.5, r1 = 0.6, h0 = 0.01, dist = r0 + r1 - h0;
  Grains g;
  g.add(cx - dist / 2, cy, r0);
  g.add(cx + dist / 2, cy, r1);
  const std::vector<double> x0 = g.x, y0 = g.y;
  World w(std::move(g), dom, cfg);
  // Preload: half the Coulomb cap, sticking.
  const double kn = cfg.material.kn(), kt = cfg.material.kt(), mu = cfg.material.mu;
  EXPECT_EQ(w.pairs().size(), 1u);
  Pair& p0 = w.pairs_mut().at(0);
  p0.touching = true;
  p0.ut = 0.5 * mu * kn * h0 / kt;
  const double Omega = 2 * std::numbers::pi / (steps * w.dt());
  Result res;
  int last_image = -1;
  for (int k = 0; k <= steps; ++k) {
    const double a = 2 * std::numbers::pi * k / steps, c = std::cos(a), s = std::sin(a);
    Grains& gm = w.grains_mut();
    for (std::size_t i = 0; i < gm.size(); ++i) {
      const std::uint32_t id = gm.id[i];
      const double X = px + c * (x0[id] - px) - s * (y0[id] - py),
                   Y = py + s * (x0[id] - px) + c * (y0[id] - py);
      gm.x[i] = X;
      gm.y[i] = Y;
      gm.vx[i] = -Omega * (Y - py);
      gm.vy[i] = Omega * (X - px);
      gm.w[i] = Omega;
    }
    w.invalidate(); // rebuild (and wrap, and renumber) every step: the history must follow
    w.compute_forces(true);
    ++res.steps;
    const Pair& p = w.pairs().at(0);
    EXPECT_TRUE(p.touching);
    if (k == 0) res.ft0 = p.ft;
    res.max_rel_change = std::max(res.max_rel_change, std::fabs(p.ft / res.ft0 - 1));
    res.sliding_steps += p.sliding;
    if (p.image != last_image) ++res.image_changes;
    last_image = p.image;
    EXPECT_NEAR(p.fn, kn * h0, 1e-9 * kn * h0); // no normal motion either
  }
  return res;
}

// Tolerance 1e-9 relative on Ft: what moves ut is only the round-off of a relative contact-point
// velocity made of terms of size Omega d (about 1e-16 Omega d per step, 2 pi 1e-16 d over the
// turn, against a preload of 4e-3), far below what one lever-arm error would cause (above).
TEST(TangentialFrame, StickingPairRotatedRigidlyKeepsFtAndSticks) {
  const auto r = rotate_pair(Domain{}, 3.0, -2.0, 0.3, 0.1, 4000);
  EXPECT_EQ(r.sliding_steps, 0);
  EXPECT_LT(r.max_rel_change, 1e-9);
  EXPECT_NE(r.ft0, 0.0);
  std::printf("open: |Ft| %.6e kept to %.1e over 360 degrees, %d sliding steps\n", std::fabs(r.ft0),
              r.max_rel_change, r.sliding_steps);
}

// The same pair carried once around the origin in a periodic sector of 2 pi / 4: it crosses the
// seam four times, the partner changes image and both grains are wrapped and renumbered on the
// way; the contact history must ride along unchanged.
TEST(TangentialFrame, StickingPairCarriedAroundASectorAcrossTheSeam) {
  Domain dom;
  dom.kind = Domain::Kind::Sector;
  dom.theta = std::numbers::pi / 2;
  const auto r = rotate_pair(dom, 6.0 * std::cos(0.3), 6.0 * std::sin(0.3), 0.0, 0.0, 4000);
  EXPECT_EQ(r.sliding_steps, 0);
  EXPECT_LT(r.max_rel_change, 1e-9);
  EXPECT_GE(r.image_changes, 4); // it did straddle the seam
  std::printf("sector: |Ft| kept to %.1e, %d image changes, %d sliding steps\n", r.max_rel_change,
              r.image_changes, r.sliding_steps);
}

} // namespace
