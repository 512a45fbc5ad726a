// Conservation: energy of an elastic frictionless gas over 1e5 steps (Verlet's error stays
// bounded, Gear's slowly decays), and momentum and angular momentum of a free cluster with
// friction (every pair force is equal and opposite and the lever arms add up to the distance
// of the centres, so both are conserved to round-off).
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.hpp"

using namespace couette;

namespace {

World elastic_gas(Integrator integ, std::size_t n) {
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.material.e = 1;
  cfg.material.mu = 0;
  cfg.dt_over_tc = 0.02; // the usual tc/50
  BoxSpec b;
  b.n = n;
  b.phi = 0.5;
  b.speed = 1;
  b.seed = 7;
  Domain dom;
  dom.kind = Domain::Kind::PeriodicBox;
  Grains g = box_grains(b, dom.Lx, dom.Ly);
  return World(std::move(g), dom, cfg);
}

struct Drift {
  double max_rel = 0, final_rel = 0;
  std::uint64_t collisions_proxy = 0;
};

Drift energy_drift(World& w, std::uint64_t steps) {
  const double e0 = w.kinetic_energy() + w.elastic_energy();
  Drift d;
  for (std::uint64_t k = 0; k < steps; ++k) {
    w.step();
    if (k % 100 == 99) {
      const double rel = (w.kinetic_energy() + w.elastic_energy()) / e0 - 1;
      d.max_rel = std::max(d.max_rel, std::fabs(rel));
      d.final_rel = rel;
    }
  }
  return d;
}

// Elastic gas of 300 grains in a periodic box, tc/50, 1e5 steps (about 1e4 collisions).
// Verlet: every collision leaves an energy error of order (omega0 dt)^2 with a sign set by where
// the contact opens and closes within a step (the elastic restitution error, rms ~2e-4 at tc/50,
// test_integrators), so the total wanders like the square root of the number of collisions,
// about 1e-6 x sqrt(1e4) x (collision energy / total) ~ 3e-4, with no systematic drift; measured
// max 2.4e-4. Bound: 1e-3 at every 100th step.
// Gear is neither time-reversible nor symplectic and loses energy slowly (SPEC: about 0.5 % per
// 1e6 steps at tc/50); measured -4.8e-4 over 1e5 steps. Bound: a loss, below 2e-3.
TEST(Conservation, ElasticGasEnergyDriftBoundedOver1e5Steps) {
  {
    World w = elastic_gas(Integrator::Verlet, 300);
    const auto d = energy_drift(w, 100000);
    EXPECT_LT(d.max_rel, 1e-3);
    EXPECT_GT(w.rebuilds(), 10u); // the grains did move around
    std::printf("verlet: max |dE/E| %.3e, final %.3e over 1e5 steps\n", d.max_rel, d.final_rel);
  }
  {
    World w = elastic_gas(Integrator::Gear, 300);
    const auto d = energy_drift(w, 100000);
    EXPECT_LT(d.final_rel, 0.0);
    EXPECT_GT(d.final_rel, -2e-3);
    std::printf("gear: max |dE/E| %.3e, final %.3e over 1e5 steps\n", d.max_rel, d.final_rel);
  }
}

struct Totals {
  double px, py, L, p_scale, L_scale;
};

Totals totals(const World& w) {
  const Grains& g = w.grains();
  Totals t{0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < g.n_free; ++i) {
    const double I = 1.0 / g.inv_I[i];
    t.px += g.m[i] * g.vx[i];
    t.py += g.m[i] * g.vy[i];
    t.L += g.m[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) + I * g.w[i];
    t.p_scale += g.m[i] * std::hypot(g.vx[i], g.vy[i]);
    t.L_scale +=
        g.m[i] * std::hypot(g.x[i], g.y[i]) * std::hypot(g.vx[i], g.vy[i]) + I * std::fabs(g.w[i]);
  }
  return t;
}

// A dense cluster of 80 frictional grains (SPEC material) in the open plane, drifting, spinning
// and rotating as a whole, with random velocities and spins: it collides and flies apart.
// Momentum: both integrators' kicks are linear in the forces and the pair forces cancel pairwise,
// so it is conserved to round-off (1e-13 of sum m|v|; measured a few 1e-16).
// Angular momentum (orbital + spin): the pair torques cancel too (b_i + b_j = |x_j - x_i|), and
// velocity Verlet conserves it exactly in exact arithmetic: x_{n+1} x v_{n+1/2} = x_n x v_{n+1/2},
// and each half kick changes L by the total torque of forces evaluated at the very positions it
// multiplies, which is zero. What remains is round-off, mostly of x += v dt (about eps |x| per
// step, correlated from step to step for a grain in free flight, so up to N eps = 2e-12 after
// N = 2e4 steps): tolerance 1e-12 of sum m |x||v| + I |w|; measured ~1e-13.
// Gear's predictor and corrector are not angular-momentum conserving (the correction is applied
// to a predicted acceleration that is no force, so its torque does not cancel): a truncation
// error, measured 7e-9 at tc/50, shrinking as dt^2 (1.7e-9 at tc/100). Tolerance 1e-7.
TEST(Conservation, FreeFrictionalClusterConservesMomentumAndAngularMomentum) {
  for (auto integ : {Integrator::Gear, Integrator::Verlet}) {
    BoxSpec b;
    b.n = 80;
    b.phi = 0.6; // the densest placement box_grains makes without overlaps
    b.speed = 1;
    b.spin = 2;
    b.seed = 11;
    double Lx, Ly;
    Grains g = box_grains(b, Lx, Ly);
    for (std::size_t i = 0; i < g.n_free; ++i) {
      const double x = g.x[i] - Lx / 2, y = g.y[i] - Ly / 2;
      g.vx[i] += 0.3 - 0.5 * y; // drift plus a rigid rotation at 0.5
      g.vy[i] += -0.2 + 0.5 * x;
    }
    WorldConfig cfg;
    cfg.integrator = integ;
    World w(std::move(g), Domain{}, cfg);
    const Totals t0 = totals(w);
    std::size_t max_contacts = 0, sliding = 0;
    double worst_p = 0, worst_L = 0;
    for (int k = 0; k < 20000; ++k) {
      w.step();
      max_contacts = std::max(max_contacts, w.contact_count());
      for (const Pair& p : w.pairs()) sliding += p.touching && p.sliding;
      if (k % 50 == 0) {
        const Totals t = totals(w);
        worst_p = std::max(worst_p, std::hypot(t.px - t0.px, t.py - t0.py) / t0.p_scale);
        worst_L = std::max(worst_L, std::fabs(t.L - t0.L) / t0.L_scale);
      }
    }
    EXPECT_GE(max_contacts, 5u); // it was a cluster, with friction at work
    EXPECT_GT(sliding, 0u);
    EXPECT_LT(worst_p, 1e-13) << to_string(integ);
    EXPECT_LT(worst_L, integ == Integrator::Verlet ? 1e-12 : 1e-7) << to_string(integ);
    std::printf("%s: max relative change of momentum %.2e, of angular momentum %.2e\n",
                to_string(integ), worst_p, worst_L);
  }
}

} // namespace
