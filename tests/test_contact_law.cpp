#include <gtest/gtest.h>
#include "sim/contact_law.hpp"

using namespace couette;

// The SPEC quotes these closed-form values to three digits; 2e-3 absolute covers that rounding.
TEST(ContactLaw, ClippedRestitutionMatchesSchwagerPoschel) {
  EXPECT_NEAR(clipped_restitution(0.1), 0.253, 2e-3);
  EXPECT_NEAR(clipped_restitution(0.9), 0.902, 2e-3);
}

// The SPEC quotes the stability limits to two digits (0.42 Gear at e = 0.1, 1.41 and 2.0 undamped).
TEST(ContactLaw, StabilityLimitsFromAmplificationMatrix) {
  EXPECT_NEAR(stability_limit_omega_dt(Integrator::Gear, 0.1), 0.42, 0.01);
  EXPECT_NEAR(stability_limit_omega_dt(Integrator::Gear, 1.0 - 1e-12), std::sqrt(2.0), 0.01);
  EXPECT_NEAR(stability_limit_omega_dt(Integrator::Verlet, 1.0 - 1e-12), 2.0, 0.01);
  EXPECT_NEAR(stability_limit_omega_dt(Integrator::Verlet, 0.1), 1.1, 0.05);
}
