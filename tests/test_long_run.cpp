// The long run of issue 11: 10^6 steps of the R25 cell with the energy ledger on, from the
// shipped steady state (assets/steady/couette_R25.ckpt: V_theta = 1, Verlet at dt/tc = 0.12,
// the defaults), through ShearRun as `couette run --from` steps it. 124 CPU seconds (362 s of
// wall time at load 8-10 on the project's 2-core VM), past the two minutes of `ctest -L hard`,
// so it has its own ctest label, `long` (README, "Tests"), and is also `slow`.
//
// Asserted: the state stays bounded (finite, overlaps under run.max_overlap), the ledger's
// residual stays a small fraction of the work in for the whole run and does not grow, and
// neither R_o nor the mean stresses (the inner wall's S and sigma_rr at the outer wall) drift:
// the mean of the last quarter is that of the first within their scatter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"
#include "sim/world.hpp"

using namespace couette;

namespace {

struct MeanAndError {
  double mean = 0, error = 0; // error: standard error of the mean from batch means
};

// The mean of v[lo, hi) and its standard error from `batches` batch means: the samples are
// correlated over a few time units, the batches (66 time units, 66 d of wall travel) are not.
MeanAndError batch_mean(const std::vector<double>& v, std::size_t lo, std::size_t hi, int batches) {
  std::vector<double> m(batches, 0.0);
  const std::size_t len = (hi - lo) / batches;
  for (int b = 0; b < batches; ++b) {
    for (std::size_t k = 0; k < len; ++k) m[b] += v[lo + b * len + k];
    m[b] /= static_cast<double>(len);
  }
  MeanAndError r;
  for (double x : m) r.mean += x / batches;
  double var = 0;
  for (double x : m) var += (x - r.mean) * (x - r.mean) / (batches - 1);
  r.error = std::sqrt(var / batches);
  return r;
}

} // namespace

TEST(HardLong, R25MillionStepsLedgerBoundedNoDrift) {
  Checkpoint info;
  World w = CheckpointIO::load(std::string(COUETTE_SOURCE_DIR) + "/assets/steady/couette_R25.ckpt",
                               &info);
  constexpr std::uint64_t kSteps = 1'000'000, kChunk = 1000;
  ShearRun run(w, shear_params(info.scene, false, kSteps), profile_options(info.scene));
  w.set_energy_ledger(true);
  std::vector<double> S, sigma, Ro, residual_share;
  std::vector<double> work, residual;
  for (std::uint64_t k = 0; k < kSteps / kChunk; ++k) {
    run.advance(kChunk);
    S.push_back(inner_wall_shear_stress(w));
    sigma.push_back(w.walls().sigma_rr_outer);
    Ro.push_back(w.walls().Ro);
    const EnergyLedger& l = w.ledger();
    work.push_back(l.work_in());
    residual.push_back(l.residual());
    residual_share.push_back(l.residual() / l.work_in());
  }
  EXPECT_TRUE(std::isfinite(w.kinetic_energy()));
  EXPECT_LT(w.max_overlap_seen(), w.config().max_overlap);
  const std::size_t n = S.size(), q = n / 4;
  ASSERT_EQ(n, kSteps / kChunk);

  // The residual: over the whole run and over each quarter, relative to the work in of that
  // span. Measured here: 0.61 % over the whole run, 0.63 % and 0.59 % in the first and last
  // quarters (R25 at V = 2.5, README "Energy ledger": 0.87 % at this dt, second order in dt).
  // The bound 2 % leaves a factor 3 for another realisation (the flow is chaotic, the share is
  // a property of dt); a step that created or lost energy, or a ledger term that drifted, would
  // pass it within the run.
  auto share = [&](std::size_t a, std::size_t b) {
    const double r0 = a ? residual[a - 1] : 0.0, w0 = a ? work[a - 1] : 0.0;
    return (residual[b - 1] - r0) / (work[b - 1] - w0);
  };
  const double first = share(0, q), last = share(n - q, n), whole = share(0, n);
  std::printf("residual / work in: whole %.4e, first quarter %.4e, last quarter %.4e\n", whole,
              first, last);
  for (std::size_t k = q; k < n; ++k) ASSERT_LT(std::abs(residual_share[k]), 0.02) << k;
  // Not growing: the last quarter's share is the first's within a factor 2 (the share of a
  // steady flow is a property of dt, not of time).
  EXPECT_LT(std::abs(last), 2 * std::abs(first) + 1e-3);

  // No drift: last quarter against first, in units of their combined standard error (batch
  // means). 4 of them: a chance failure is then rarer than 1e-4 per quantity. Measured shifts:
  // S -0.04, sigma_rr(Ro) +1.4, Ro +1.7 (Ro 50.714 +- 0.007 and 50.735 +- 0.010).
  struct Q {
    const char* name;
    const std::vector<double>& v;
  };
  for (const Q& x : {Q{"S", S}, Q{"sigma_rr(Ro)", sigma}, Q{"Ro", Ro}}) {
    const MeanAndError a = batch_mean(x.v, 0, q, 10), b = batch_mean(x.v, n - q, n, 10);
    const double err = std::hypot(a.error, b.error);
    std::printf("%s: first quarter %.6g +- %.2g, last quarter %.6g +- %.2g, shift %.2f sigma\n",
                x.name, a.mean, a.error, b.mean, b.error, (b.mean - a.mean) / err);
    EXPECT_LT(std::abs(b.mean - a.mean), 4 * err) << x.name;
  }
}
