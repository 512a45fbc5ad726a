// Normal impact of two equal free grains: the measured restitution and contact duration against
// the closed forms of the SPEC's law, unclipped (restitutes e exactly) and clipped (Fn >= 0,
// restitutes clipped_restitution(e) > e), for both integrators and e = 0.1, 0.5, 0.9.
#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>

#include "test_util.hpp"

using namespace couette;
using couette::testing::DampedContact;

namespace {

struct NormalImpact {
  CollisionResult res;
  double dt, tc;
};

NormalImpact normal_impact(Integrator integ, double e, bool clip, double dt_over_tc) {
  WorldConfig cfg;
  cfg.integrator = integ;
  cfg.material.e = e;
  cfg.material.mu = 0; // head-on: no tangential force; the bare law has no meaning for friction
  cfg.dt_over_tc = dt_over_tc;
  cfg.clip_normal = clip;
  Collision c; // two grains of diameter 1 (m = 1, m_ij = 1/2), approach speed 1
  World w = build_collision(c, cfg);
  NormalImpact out{run_collision(w), w.dt(), w.smallest_contact_time()};
  return out;
}

using Case = std::tuple<Integrator, double>;
class NormalImpactTest : public ::testing::TestWithParam<Case> {};

// dt = tc / 50000. Both schemes are first order with a dashpot (the damping force jumps when the
// contact closes and opens): test_integrators measures an rms error of the restitution of
// 0.1 .. 0.5 dt/tc on this contact, i.e. up to 4.4 dt/tc relative to e = 0.1 (unclipped, Verlet).
// At dt/tc = 2e-5 that is 1e-4 rms, and about twice that at the worst phase of the contact's end
// within a step: the SPEC's 1e-3 relative tolerance keeps a margin of 5.
constexpr double kDtOverTc = 2e-5;

TEST_P(NormalImpactTest, UnclippedLawRestitutesEInContactTime) {
  const auto [integ, e] = GetParam();
  const auto r = normal_impact(integ, e, false, kDtOverTc);
  ASSERT_TRUE(r.res.separated);
  // SPEC: "the unclipped law against e", 1e-3 relative.
  EXPECT_NEAR(r.res.restitution, e, 1e-3 * e);
  // The unclipped contact lasts until the overlap closes: tc = pi / wd exactly. The measured
  // duration is counted in whole steps from the step before the first overlap to the last step
  // with one, so it is within one step of tc on either side.
  EXPECT_NEAR(r.res.contact_duration, r.tc, 1.0001 * r.dt);
  std::printf("unclipped %s e=%.2f: restitution %.7f (rel err %.2e), duration/tc %.6f\n",
              to_string(integ), e, r.res.restitution, r.res.restitution / e - 1,
              r.res.contact_duration / r.tc);
}

TEST_P(NormalImpactTest, ClippedLawRestitutesSchwagerPoschelValue) {
  const auto [integ, e] = GetParam();
  const auto r = normal_impact(integ, e, true, kDtOverTc);
  ASSERT_TRUE(r.res.separated);
  const double expected = clipped_restitution(e);
  EXPECT_GT(expected, e); // the clipped contact always restitutes more than the bare law
  // Same 1e-3 relative tolerance and the same first-order error budget as the unclipped law.
  EXPECT_NEAR(r.res.restitution, expected, 1e-3 * expected);
  // The force vanishes at t* = clipped_contact_time, before the overlap closes; from then on the
  // grains fly apart freely, so the overlap lasts t* + h(t*) / |dh/dt(t*)|. One step either side.
  const double m_ij = 0.5, kn = 1e4;
  const double ts = clipped_contact_time(kn, m_ij, e);
  const DampedContact osc{std::sqrt(kn / m_ij), damping_ratio(e), 1.0};
  // t* is where kn h + gn dh/dt vanishes (round-off of the closed form, relative to kn h_max).
  const double gn = 2 * osc.zeta * std::sqrt(m_ij * kn);
  EXPECT_NEAR((kn * osc.h(ts) + gn * osc.hdot(ts)) / (kn * osc.v0 / osc.w0), 0.0, 1e-12);
  const double overlap_time = ts + osc.h(ts) / -osc.hdot(ts);
  EXPECT_NEAR(r.res.contact_duration, overlap_time, 1.0001 * r.dt);
  std::printf("clipped %s e=%.2f: restitution %.7f vs %.7f (rel err %.2e)\n", to_string(integ), e,
              r.res.restitution, expected, r.res.restitution / expected - 1);
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, NormalImpactTest,
                         ::testing::Combine(::testing::Values(Integrator::Gear, Integrator::Verlet),
                                            ::testing::Values(0.1, 0.5, 0.9)),
                         couette::testing::integrator_and_e_name);

} // namespace
