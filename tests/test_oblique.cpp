// Oblique impacts of a disk on a wall grain (infinite mass), after Chung & Ooi (2011): rebound
// spin and tangential velocity against closed forms derived for this model, in the sticking and
// the gross-sliding regimes; the Coulomb bound |Ft| <= mu Fn at every step of every impact.
//
// The model (SPEC, ARCHITECTURE): Fn = kn h (+ gn dh/dt, clipped at 0), ut advanced by the contact-
// point tangential velocity vt = v_t + w b with lever arm b = r - h/2, Ft = -kt ut capped at mu Fn.
// Disk: d = 1, R = 1/2, m = 1, I = m d^2 / 8 = m R^2 / 2. Wall grain: fixed, no spin.
//
// Sliding throughout (|Ft| = mu Fn at every step): the tangential impulse is mu times the normal
// one, Jn = m (1 + e) vn, so
//     vt_centre' = vt_centre - mu (1 + e) vn,      w' = w - mu (1 + e) vn m R / I = w - 2 mu (1 + e) vn / R.
// It needs the contact point to slip from the first step, kt vt > mu kn vn (ut starts at 0 and Fn
// at 0 when e = 1: tan a > 2 mu), and to keep slipping the same way to the end: the contact-point
// velocity vt - 3 mu (1 + e) vn stays > 0 (3 = m (1/m + R^2/I)): tan a > 3 mu (1 + e) = 6 mu.
// Sticking throughout (mu so large that the cap is never reached while Fn > 0): the contact point
// is an undamped oscillator ut'' = -kt (1/m + b^2/I) ut = -omega_t^2 ut, omega_t^2 = 3 kt / m, started
// with ut = 0, ut' = vt0 and running while Fn > 0, i.e. for t* = tc (e = 1) or the clipped contact
// time (e < 1; afterwards Fn = 0 caps Ft at 0). Hence, with c = cos(omega_t t*),
//     vt_contact' = vt0 c,   vt_centre' = vt_centre - vt0 (1 - c) / 3,   w' = w - 2 vt0 (1 - c) / (3 R).
//
// What is not exact, and the tolerances that follow:
//  - the lever arm is r - h/2, not R: a relative change h/(2R) <= vn / (omega0 R) = 2e-4 at the
//    speed used here (|v| = 0.01, h_max = vn sqrt(m/kn) <= 1e-4);
//  - the line of centres turns while the disk moves along the wall grain: by vt tc / (R + Rw) <= 7e-6
//    rad for a wall grain of diameter 100 (it plays the flat wall of Chung & Ooi);
//  - time stepping: the contact opens and closes between steps, a first-order error in dt/tc; at
//    dt/tc = 1e-4 it is of order omega_t dt ~ 4e-4 on the phase omega_t t*.
// So closed forms are checked to 2e-3 of the incoming speed (a few times the sum of the above).
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.hpp"

using namespace couette;

namespace {

constexpr double kR = 0.5, kRw = 50.0, kSpeed = 0.01;

struct Impact {
  double vn, vt, w0; // incoming normal and tangential centre velocity, spin
  CollisionResult res;
  double vx_after = 0;
  // per-step checks over the whole contact
  double max_ratio = 0;         // max |Ft| / (mu Fn) with Fn > 0
  double max_ft_without_fn = 0; // max |Ft| on steps where Fn = 0
  int sliding_steps = 0, contact_steps = 0;
};

World make_world(const WorldConfig& cfg, double angle_deg, double w0) {
  Grains g;
  const double a = angle_deg * std::numbers::pi / 180;
  const std::size_t i = g.add(-(kR + kRw) - 1e-6, 0.0, kR);
  g.vx[i] = kSpeed * std::cos(a);
  g.vy[i] = kSpeed * std::sin(a);
  g.w[i] = w0;
  g.add(0.0, 0.0, kRw, GrainKind::InnerWall);
  return World(std::move(g), Domain{}, cfg);
}

Impact impact(Integrator integ, double e, double mu, double angle_deg, double w0 = 0) {
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.material.e = e;
  cfg.material.mu = mu;
  cfg.dt_over_tc = 1e-4;
  Impact out;
  const double a = angle_deg * std::numbers::pi / 180;
  out.vn = kSpeed * std::cos(a);
  out.vt = kSpeed * std::sin(a);
  out.w0 = w0;
  {
    World w = make_world(cfg, angle_deg, w0);
    out.res = run_collision(w);
    out.vx_after = w.grains().vx[0];
  }
  // The same impact again, stepped by hand to look at every step's contact force.
  World w = make_world(cfg, angle_deg, w0);
  bool touched = false;
  for (std::uint64_t k = 0; k < out.res.steps; ++k) {
    w.step();
    const Pair& p = w.pairs().at(0);
    if (!p.touching) continue;
    touched = true;
    ++out.contact_steps;
    out.sliding_steps += p.sliding;
    if (p.fn > 0) out.max_ratio = std::max(out.max_ratio, std::fabs(p.ft) / (mu * p.fn));
    else out.max_ft_without_fn = std::max(out.max_ft_without_fn, std::fabs(p.ft));
  }
  EXPECT_TRUE(touched);
  return out;
}

void expect_coulomb(const Impact& r) {
  // The cap is applied as ft = copysign(mu fn, ft): equality up to round-off when sliding.
  EXPECT_LE(r.max_ratio, 1 + 1e-12);
  EXPECT_EQ(r.max_ft_without_fn, 0.0);
}

constexpr double kTol = 2e-3 * kSpeed;

class ObliqueTest : public ::testing::TestWithParam<Integrator> {};

TEST_P(ObliqueTest, GrossSlidingMatchesImpulseRatioMu) {
  const Integrator integ = GetParam();
  struct C {
    double mu, angle;
  };
  // tan a > 6 mu in every case (31 deg for mu = 0.1, 67.4 deg for mu = 0.4).
  for (const C c : {C{0.1, 45}, C{0.1, 60}, C{0.1, 80}, C{0.4, 75}, C{0.4, 85}}) {
    SCOPED_TRACE(::testing::Message()
                 << to_string(integ) << " mu=" << c.mu << " angle=" << c.angle);
    const auto r = impact(integ, 1.0, c.mu, c.angle);
    ASSERT_TRUE(r.res.separated);
    expect_coulomb(r);
    // Sliding at every contact step but the last, whose overlap may be a round-off sliver.
    EXPECT_GE(r.sliding_steps, r.contact_steps - 1);
    const double e = 1.0;
    EXPECT_NEAR(r.vx_after, -e * r.vn, kTol);
    EXPECT_NEAR(r.res.vt_after, r.vt - c.mu * (1 + e) * r.vn, kTol);
    EXPECT_NEAR(r.res.rebound_spin * kR, -2 * c.mu * (1 + e) * r.vn, kTol);
    // The impulse ratio itself: each step's Ft is exactly mu Fn and both are integrated by the
    // same linear scheme, so only the turn of the line of centres (7e-6) separates it from mu.
    const double ratio = (r.vt - r.res.vt_after) / (r.vn - r.vx_after);
    EXPECT_NEAR(ratio, c.mu, 1e-4 * c.mu);
    std::printf(
        "sliding %s mu=%.1f a=%2.0f: vt' %.6e (closed %.6e), R w' %.6e (closed %.6e), ratio/mu-1 "
        "%.1e\n",
        to_string(integ), c.mu, c.angle, r.res.vt_after, r.vt - c.mu * 2 * r.vn,
        r.res.rebound_spin * kR, -2 * c.mu * 2 * r.vn, ratio / c.mu - 1);
  }
}

TEST_P(ObliqueTest, StickingMatchesTangentialOscillator) {
  const Integrator integ = GetParam();
  const double kn = 1e4, kt = 0.5 * kn, m = 1, I = m * kR * kR / 2;
  const double omega_t = std::sqrt(kt * (1 / m + kR * kR / I));
  struct C {
    double e, angle, w0;
  };
  for (const C c : {C{1.0, 10, 0}, C{1.0, 45, 0}, C{1.0, 80, 0}, C{0.5, 30, 0}, C{0.1, 30, 0},
                    C{1.0, 0, 0.03}, C{0.5, 20, -0.05}}) {
    SCOPED_TRACE(::testing::Message()
                 << to_string(integ) << " e=" << c.e << " angle=" << c.angle << " w0=" << c.w0);
    const double mu =
        1e6; // the cap mu Fn is out of reach except in the contact's last round-off step
    const auto r = impact(integ, c.e, mu, c.angle, c.w0);
    ASSERT_TRUE(r.res.separated);
    expect_coulomb(r);
    const double ts = c.e == 1.0 ? contact_time(kn, m, 1.0) : clipped_contact_time(kn, m, c.e);
    const double cs = std::cos(omega_t * ts);
    const double vt0 = r.vt + c.w0 * kR; // contact-point velocity (lever arm R before contact)
    const double dv = vt0 * (1 - cs) / 3;
    EXPECT_NEAR(r.res.vt_after, r.vt - dv, kTol);
    EXPECT_NEAR(r.res.rebound_spin * kR, c.w0 * kR - 2 * dv, kTol);
    // Contact-point velocity after the impact: vt0 cos(omega_t t*) (tangential "restitution" -c).
    EXPECT_NEAR(r.res.vt_after + r.res.rebound_spin * kR, vt0 * cs, kTol);
    // Sticking: no slip while the normal force holds (the clipped tail has Fn = 0 and slides).
    EXPECT_LE(r.max_ratio, 1.0);
    std::printf(
        "sticking %s e=%.1f a=%2.0f w0=%5.2f: vt' %.6e (closed %.6e), R w' %.6e (closed %.6e)\n",
        to_string(integ), c.e, c.angle, c.w0, r.res.vt_after, r.vt - dv, r.res.rebound_spin * kR,
        c.w0 * kR - 2 * dv);
  }
}

// The SPEC material (mu = 0.4, e = 0.1) between two free grains at speed 1, across the regimes
// (stick, stick-slip, gross slip): the Coulomb bound holds at every step.
TEST_P(ObliqueTest, CoulombBoundAtEveryStepAcrossAngles) {
  const Integrator integ = GetParam();
  for (double angle : {5.0, 15.0, 30.0, 45.0, 60.0, 75.0, 89.0}) {
    for (bool wall : {false, true}) {
      WorldConfig cfg;
      cfg.integrator = integ;
      cfg.dt_over_tc = 0.02;
      Collision c;
      c.angle_deg = angle;
      c.wall_target = wall;
      World w = build_collision(c, cfg);
      bool touched = false;
      double worst = 0;
      for (int k = 0; k < 100000; ++k) {
        w.step();
        // (the pair leaves the list at a rebuild once the grains are apart)
        if (w.pairs().empty() || !w.pairs()[0].touching) {
          if (touched) break;
          continue;
        }
        const Pair& p = w.pairs()[0];
        touched = true;
        if (p.fn > 0) worst = std::max(worst, std::fabs(p.ft) / (0.4 * p.fn));
        else EXPECT_EQ(p.ft, 0.0);
      }
      EXPECT_TRUE(touched);
      EXPECT_LE(worst, 1 + 1e-12) << to_string(integ) << " angle " << angle
                                  << (wall ? " wall" : " grain");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, ObliqueTest,
                         ::testing::Values(Integrator::Gear, Integrator::Verlet),
                         [](const auto& info) { return std::string(to_string(info.param)); });

} // namespace
