// Integrator verification: the order of convergence of the rebound velocity, and the stability
// limit that scene validation enforces (World::max_dt_over_tc), on held contacts.
#include <gtest/gtest.h>

#include <cstdio>

#include "sim/scene.hpp"
#include "test_util.hpp"

using namespace couette;
using couette::testing::loglog_slope;

namespace {

// Head-on impact of two free grains of diameter 1 (m_ij = 1/2) at relative speed 1, the contact
// closing a fraction `phase` of a step after a whole number of steps. Returns the measured
// restitution.
double restitution_at(Integrator integ, double e, bool clip, double dt_over_tc, double phase) {
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.material.e = e;
  cfg.material.mu = 0;
  cfg.clip_normal = clip;
  const double tc = contact_time(cfg.material.kn(), 0.5, e);
  cfg.dt = dt_over_tc * tc;
  Grains g;
  const double gap = (3.0 + phase) * cfg.dt; // relative speed 1
  const std::size_t i = g.add(-1.0 - gap, 0.0, 0.5);
  g.vx[i] = 1.0;
  g.add(0.0, 0.0, 0.5);
  World w(std::move(g), Domain{}, cfg);
  const auto res = run_collision(w);
  EXPECT_TRUE(res.separated);
  return res.restitution;
}

// Where the contact closes inside a step, and where it opens, change the error of a fixed-step
// scheme at leading order (for some combinations the leading terms cancel by accident: a
// time-symmetric scheme on a contact lasting a whole number of steps). So the error at a nominal
// step dt = tc / N is the rms over 16 impacts whose entry phase and tc/dt in [N, N + 1) are
// spread over the step (stratified, golden-ratio pairing): that rms scales with the order.
double rms_error(Integrator integ, double e, bool clip, double N, double exact) {
  double s = 0;
  const int n = 16;
  const double golden = 0.6180339887498949;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n;
    const double phase = std::fmod((k + 0.5) * golden, 1.0);
    const double err = restitution_at(integ, e, clip, 1.0 / (N + u), phase) - exact;
    s += err * err;
  }
  return std::sqrt(s / n);
}

struct Convergence {
  double slope;
  std::vector<double> dts, errs;
};

Convergence convergence(Integrator integ, double e, bool clip) {
  const double exact = clip ? clipped_restitution(e) : e;
  Convergence c;
  for (double N = 25; N < 801; N *= 2) {
    c.dts.push_back(1.0 / N);
    c.errs.push_back(rms_error(integ, e, clip, N, exact));
  }
  c.slope = loglog_slope(c.dts, c.errs);
  std::printf("%s e=%.1f %s: slope %.3f; err/tc:", to_string(integ), e,
              clip ? "clipped" : "unclipped", c.slope);
  for (std::size_t k = 0; k < c.dts.size(); ++k) std::printf(" %.3g@%.4g", c.errs[k], c.dts[k]);
  std::printf("\n");
  return c;
}

// Damped contacts: the dashpot force jumps when a contact closes and when it opens, so every
// fixed-step scheme is first order in dt. The fitted slope over dt = tc/25 .. tc/800 is stated in
// the output; measured 0.99..1.01 for both integrators. Tolerance +-0.1: the rms over 16 impacts
// per dt still carries some sampling noise (a few hundredths in the slope).
TEST(Convergence, DampedImpactIsFirstOrder) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    for (const auto& [e, clip] :
         {std::pair{0.1, true}, std::pair{0.1, false}, std::pair{0.9, true}}) {
      const auto c = convergence(integ, e, clip);
      EXPECT_NEAR(c.slope, 1.0, 0.1)
          << to_string(integ) << " e=" << e << (clip ? " clipped" : " unclipped");
    }
  }
}

// Elastic contact (e = 1, no dashpot): the force is continuous, only its derivative jumps at
// contact, and both schemes show second order (measured 1.99 Gear, 2.00 Verlet). Same +-0.1.
TEST(Convergence, ElasticImpactIsSecondOrder) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    const auto c = convergence(integ, 1.0, true);
    EXPECT_NEAR(c.slope, 2.0, 0.1) << to_string(integ);
  }
}

// ---------------------------------------------------------------------------------------------
// Stability. A grain of diameter 1 rests on a wall grain under gravity: the contact is held for as
// long as the test runs, with the pair's own omega0 = sqrt(kn/m) and zeta (m_ij = m for a wall),
// and World's dt = dt_over_tc * tc of that very pair (the only free grain).

struct Held {
  bool blew_up = false;
  std::string what;
  std::uint64_t steps = 0;
  double dev0 = 0, dev_end = 0; // |h - h0| at start and the largest over the last 100 steps
};

Held held_contact(Integrator integ, double e, bool clip, double dt_over_tc, std::uint64_t steps,
                  double h0) {
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.material.e = e;
  cfg.material.mu = 0;
  cfg.clip_normal = clip;
  cfg.dt_over_tc = dt_over_tc;
  cfg.max_overlap = 0.1;
  cfg.gravity_y = -h0 * cfg.material.kn(); // m = 1: equilibrium overlap h0
  Grains g;
  const double start = h0 * (1 + 1e-3); // perturbed off equilibrium
  g.add(0.0, 1.0 - start, 0.5);
  g.add(0.0, 0.0, 0.5, GrainKind::InnerWall);
  World w(std::move(g), Domain{}, cfg);
  Held out;
  out.dev0 = start - h0;
  try {
    for (std::uint64_t k = 0; k < steps; ++k) {
      w.step();
      ++out.steps;
      const double dev = std::fabs(1.0 - w.grains().y[0] - h0);
      if (k + 100 >= steps) out.dev_end = std::max(out.dev_end, dev);
    }
  } catch (const BlowUp& b) {
    out.blew_up = true;
    out.what = b.what();
  }
  return out;
}

// Steps for the perturbation to grow by 1e4 at spectral radius rho, three times over.
std::uint64_t growth_steps(double rho) {
  return static_cast<std::uint64_t>(3 * std::log(1e4) / std::log(rho)) + 1;
}

// What validation enforces is the linear limit: World::max_dt_over_tc is the largest omega0 dt of
// the one-step amplification matrix, converted to dt / tc. With mu = 0 it is the damped normal
// mode alone; with friction it is also bounded by the undamped tangential mode.
TEST(Stability, ValidationEnforcesTheAmplificationMatrixLimit) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet})
    for (double e : {0.1, 0.5, 0.9, 1.0}) {
      Material m;
      m.e = e;
      m.mu = 0;
      const double z = damping_ratio(e);
      const double normal =
          stability_limit_omega_dt(integ, e) * std::sqrt(1 - z * z) / std::numbers::pi;
      // Definition, to round-off.
      EXPECT_NEAR(World::max_dt_over_tc(integ, m), normal, 1e-12 * normal);
      m.mu = 0.4;
      const double tangential = stability_limit_omega_dt(integ, 1.0) / std::sqrt(3 * m.kt_over_kn) *
                                std::sqrt(1 - z * z) / std::numbers::pi;
      EXPECT_NEAR(World::max_dt_over_tc(integ, m), std::min(normal, tangential), 1e-12 * normal);
      // The scene gate: 0.1 % below the limit is accepted, 0.1 % above is rejected with the key.
      for (double mu : {0.0, 0.4}) {
        Scene s = default_scene();
        // With a dt below every limit tested: the default (Verlet's) is past Gear's.
        s.set_all({std::string("run.integrator=") + to_string(integ), "run.dt_over_tc=0.01"});
        s.set_value("material.mu", mu);
        s.set_value("material.e", e);
        m.mu = mu;
        const double lim = World::max_dt_over_tc(integ, m);
        EXPECT_NO_THROW(s.set_value("run.dt_over_tc", 0.999 * lim));
        try {
          s.set_value("run.dt_over_tc", 1.001 * lim);
          ADD_FAILURE() << "dt_over_tc above the limit accepted for " << to_string(integ)
                        << " e=" << e;
        } catch (const SceneError& err) {
          EXPECT_NE(std::string(err.what()).find("run.dt_over_tc"), std::string::npos)
              << err.what();
          EXPECT_NE(std::string(err.what()).find("stability limit"), std::string::npos)
              << err.what();
        }
      }
    }
}

using StabCase = std::tuple<Integrator, double>;
class HeldContactStability : public ::testing::TestWithParam<StabCase> {};

// The bare (unclipped) law on a held contact is exactly the linear damped oscillator the limit
// is derived for: the deviation from equilibrium is multiplied each step by the amplification
// matrix. 2 % above the limit it grows (radius 1.02 .. 1.4 per step) until the overlap passes
// run.max_overlap = 0.1 (equilibrium overlap 0.08, so the contact never opens first): a BlowUp
// naming the overlap, thrown with finite values, well within 3 growths by 1e4. 2 % below, the same
// contact run ten times as long stays bounded and its deviation decays (by 1e-6 and more).
TEST_P(HeldContactStability, BareLawBlowsUpJustAboveLimitAndNotJustBelow) {
  const auto [integ, e] = GetParam();
  Material m;
  m.e = e;
  m.mu = 0;
  const double lim = World::max_dt_over_tc(integ, m);
  const double wdt = stability_limit_omega_dt(integ, e), z = damping_ratio(e);
  const double rho_above = amplification_radius(integ, 1.02 * wdt, z);
  ASSERT_GT(rho_above, 1.0);
  const std::uint64_t n = growth_steps(rho_above);
  const auto above = held_contact(integ, e, false, 1.02 * lim, n, 0.08);
  EXPECT_TRUE(above.blew_up) << to_string(integ) << " e=" << e << ": no blow-up in " << n
                             << " steps";
  EXPECT_NE(above.what.find("overlap"), std::string::npos) << above.what;
  const auto below = held_contact(integ, e, false, 0.98 * lim, 10 * n, 0.08);
  EXPECT_FALSE(below.blew_up) << below.what;
  EXPECT_LT(below.dev_end, below.dev0 * 1e-6);
  std::printf(
      "%s e=%.1f: limit dt/tc %.4f (omega0 dt %.4f); 1.02x blew up at step %llu, 0.98x bounded "
      "over %llu steps\n",
      to_string(integ), e, lim, wdt, static_cast<unsigned long long>(above.steps),
      static_cast<unsigned long long>(below.steps));
}

// The SPEC's clipped law is the same linear system while Fn > 0. It blows up above the limit too,
// except for Gear at e = 0.1: there the unstable mode is a fast oscillation whose dashpot force
// pulls, the clip removes that pull, and the growth saturates into a spurious, bounded rattle of
// the contact. It is still unstable in the only sense that matters: the perturbation grows
// (by more than 10x) instead of decaying (below the limit it falls by 1e-6 and more). The
// blow-up detector cannot see that rattle, which is why validation enforces the linear limit.
TEST_P(HeldContactStability, ClippedLawGrowsJustAboveLimitAndDecaysJustBelow) {
  const auto [integ, e] = GetParam();
  Material m;
  m.e = e;
  m.mu = 0;
  const double lim = World::max_dt_over_tc(integ, m);
  const double rho_above =
      amplification_radius(integ, 1.02 * stability_limit_omega_dt(integ, e), damping_ratio(e));
  const std::uint64_t n = growth_steps(rho_above);
  const auto above = held_contact(integ, e, true, 1.02 * lim, n, 0.08);
  if (!above.blew_up) {
    EXPECT_TRUE(integ == Integrator::Gear && e < 0.2)
        << to_string(integ) << " e=" << e << ": no blow-up";
    EXPECT_GT(above.dev_end, 10 * above.dev0);
  }
  const auto below = held_contact(integ, e, true, 0.98 * lim, 10 * n, 0.08);
  EXPECT_FALSE(below.blew_up) << below.what;
  EXPECT_LT(below.dev_end, below.dev0 * 1e-6);
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, HeldContactStability,
                         ::testing::Combine(::testing::Values(Integrator::Gear, Integrator::Verlet),
                                            ::testing::Values(0.1, 0.5, 0.9)),
                         couette::testing::integrator_and_e_name);

// A deliberately unstable dt, set directly and so past validation (4x Verlet's limit on the SPEC
// material, a box of colliding grains), is caught as a BlowUp naming step, grain and value: the
// run stops on the overlap check before any value turns non-finite.
TEST(Stability, UnstableDtBypassingValidationIsABlowUpNotANaN) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    WorldConfig cfg;
    cfg.integrator = integ;
    BoxSpec b;
    b.n = 100;
    b.phi = 0.6;
    Domain dom;
    dom.kind = Domain::Kind::PeriodicBox;
    Grains g = box_grains(b, dom.Lx, dom.Ly);
    const double tc_min = World(g, dom, cfg).smallest_contact_time();
    cfg.dt = 4 * World::max_dt_over_tc(integ, cfg.material) * tc_min;
    World w(std::move(g), dom, cfg);
    try {
      w.run(100000);
      ADD_FAILURE() << to_string(integ) << ": no blow-up";
    } catch (const BlowUp& err) {
      EXPECT_NE(std::string(err.what()).find("blow-up at step"), std::string::npos);
      EXPECT_TRUE(std::isfinite(err.value)) << err.what();
      EXPECT_LT(err.step, 100000u);
      for (std::size_t i = 0; i < w.grains().n_free; ++i) {
        ASSERT_TRUE(std::isfinite(w.grains().x[i]) && std::isfinite(w.grains().vx[i]))
            << "grain " << i;
      }
    }
  }
}

} // namespace
