// Internal variables of Appendix C against fields whose answer is known: the velocity and spin
// fluctuations of grains that follow a prescribed mean profile plus noise of known variance,
// and the contact counts Z and M of a small hand-built packing (docs/fidelity.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "sim/contact_census.hpp"
#include "sim/builders.hpp"
#include "sim/profiles.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"
#include "test_util.hpp"

using namespace couette;

namespace {
constexpr double kPi = std::numbers::pi;

using couette::testing::sector_world;
} // namespace

// Grains placed uniformly over an annulus, redrawn at every sample like a flowing material,
// move with the mean profile u_theta = G (r_out - r_i), u_r = 0, spin -G/2 (the affine value),
// plus independent Gaussian noise of standard deviations s_t, s_r, s_w. The fluctuations of
// Appendix C are then s_t, s_r, s_w at every r. The shear rate G = 2 is large on purpose: an
// estimator that lets the mean gradient leak gets, on the smoothed profile, the mean's spread
// over the 3 d window, (G 3)^2 / 12 = 3 (dv_theta = 1.7 for 0.1); on the fine profile, the
// gradient across a grain's width, G^2 <(r - r_i)^2> ~ G^2 / 16 (0.5 for 0.1), and through
// the spin's share of the rigid field s_w^2 / 16 more. Statistics: each interior fine bin holds
// about 2.4e4 grain draws, so a standard deviation is known to ~0.5 %; 3 % is 6 of those.
TEST(InternalVariables, FluctuationsOfANoisyShearFlowAreTheNoise) {
  const double Theta = kPi / 2, r_in = 20.0, r_out = 40.0, G = 2.0;
  const double s_t = 0.1, s_r = 0.05, s_w = 0.3;
  const int n = 2000, samples = 200;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<std::array<double, 3>> xyr(n, {r_in + 1, 0.5, 0.5});
  World w = sector_world(xyr, Theta);
  Grains& g = w.grains_mut();
  ProfileAccumulator acc(r_in - 2, r_out + 2, Theta);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const double rc = std::sqrt(r_in * r_in + U(rng) * (r_out * r_out - r_in * r_in));
      const double th = U(rng) * Theta, a = 0.4 + 0.2 * U(rng);
      const double ut = G * (r_out - rc) + s_t * N(rng), ur = s_r * N(rng);
      const double c = std::cos(th), sn = std::sin(th);
      g.x[i] = rc * c;
      g.y[i] = rc * sn;
      g.r[i] = a;
      g.vx[i] = ur * c - ut * sn;
      g.vy[i] = ur * sn + ut * c;
      g.w[i] = -0.5 * G + s_w * N(rng);
    }
    acc.sample(w);
  }
  auto check = [&](const SnapshotProfiles& p, const char* what) {
    const auto& r = *p.column("r");
    int bins = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      if (r[k] < r_in + 2 || r[k] > r_out - 2)
        continue; // away from the edges of the grains' annulus
      ++bins;
      EXPECT_NEAR((*p.column("dv_theta"))[k], s_t, 0.03 * s_t) << what << " r = " << r[k];
      EXPECT_NEAR((*p.column("dv_r"))[k], s_r, 0.03 * s_r) << what << " r = " << r[k];
      EXPECT_NEAR((*p.column("domega"))[k], s_w, 0.03 * s_w) << what << " r = " << r[k];
    }
    EXPECT_GT(bins, 20) << what;
  };
  check(acc.fine(), "fine");
  check(acc.smoothed(), "smoothed");
}

// A grain with twice the mean spin of its neighbours, or one drifting for half the run: the
// long-time definition counts a slow change of a grain's velocity as fluctuation (Appendix C:
// q(r, theta)^2 is averaged in time before the mean's square is taken). Two velocities u +- a,
// each for half the samples, give a standard deviation a exactly.
TEST(InternalVariables, FluctuationIsOverTheLongTimeAverage) {
  const double Theta = kPi / 2, R = 30.0, a = 0.2;
  std::vector<std::array<double, 3>> xyr;
  for (int k = 0; k < 20; ++k) {
    const double th = (k + 0.5) * Theta / 20;
    xyr.push_back({R * std::cos(th), R * std::sin(th), 0.5});
  }
  World w = sector_world(xyr, Theta);
  Grains& g = w.grains_mut();
  ProfileAccumulator acc(R - 2, R + 2, Theta);
  for (int s = 0; s < 10; ++s) {
    const double ut = 1.0 + (s < 5 ? a : -a);
    for (std::size_t i = 0; i < g.n_free; ++i) {
      const double c = g.x[i] / R, sn = g.y[i] / R;
      g.vx[i] = -ut * sn;
      g.vy[i] = ut * c;
    }
    acc.sample(w);
  }
  const auto p = acc.fine();
  const auto& r = *p.column("r");
  ASSERT_GT(r.size(), 5u);
  for (std::size_t k = 0; k < r.size(); ++k)
    EXPECT_NEAR((*p.column("dv_theta"))[k], a, 1e-9) << "r = " << r[k];
}

namespace {
// A hand-built packing in a sector, each pair chosen for one case of the counting rule:
//   A-B  overlap 0.01 at rest: Fn = kn h = 100, elastic ut set past the cap: sliding;
//   A-C  overlap 0.005, C leaving at speed 2: kn h + gn hdot < 0, so Fn = 0 under the clipped
//        law (overlapping, no force: not a contact) and Fn < 0 under the unclipped one (a
//        contact in tension: counted, not sliding);
//   A-W  A on a wall grain, overlap 0.002, ut below the cap: a contact of A only, sticking;
//   B-D  a gap of 0.05, inside the neighbour skin: a pair, not a contact.
struct Packing {
  World w;
  std::size_t A = 0, B = 1, C = 2, D = 3;
};
Packing hand_packing(bool clip) {
  const double th = 0.5, R = 20, ca = std::cos(th), sa = std::sin(th);
  auto at = [&](double rad, double tan) {
    return std::array<double, 2>{rad * ca - tan * sa, rad * sa + tan * ca};
  };
  const auto a = at(R, 0), b = at(R, 0.5 + 0.45 - 0.01), c = at(R + 1 - 0.005, 0),
             d = at(R, 0.95 - 0.01 + 0.45 + 0.4 + 0.05), wl = at(R - 1 + 0.002, 0);
  Grains g;
  g.add(a[0], a[1], 0.5);
  g.add(b[0], b[1], 0.45);
  g.add(c[0], c[1], 0.5);
  g.add(d[0], d[1], 0.4);
  g.add(wl[0], wl[1], 0.5, GrainKind::InnerWall);
  g.vx[2] = 2 * ca;
  g.vy[2] = 2 * sa; // C moves radially out, away from A
  Domain dom;
  dom.kind = Domain::Kind::Sector;
  dom.theta = kPi / 2;
  WorldConfig cfg;
  cfg.sort_every = 0;
  cfg.clip_normal = clip;
  Packing p{World(std::move(g), dom, cfg)};
  for (Pair& q : p.w.pairs_mut()) {
    if (q.i == 0 && q.j == 1) q.ut = 0.01;  // kt ut = 50 > mu Fn = 40
    if (q.i == 0 && q.j == 4) q.ut = 0.001; // kt ut = 5 < mu Fn = 8
  }
  p.w.compute_forces(false);
  return p;
}
} // namespace

TEST(InternalVariables, ContactCountsOfAHandBuiltPacking) {
  for (bool clip : {true, false}) {
    Packing p = hand_packing(clip);
    int pairs_overlapping = 0;
    for (const Pair& q : p.w.pairs()) pairs_overlapping += q.touching;
    ASSERT_EQ(pairs_overlapping, 3) << "A-B, A-C, A-W overlap; B-D does not";
    std::vector<double> z, zs;
    count_contacts(p.w, z, zs);
    ASSERT_EQ(z.size(), 4u);
    EXPECT_EQ(z[p.A], clip ? 2 : 3) << "clip " << clip;
    EXPECT_EQ(zs[p.A], 1);
    EXPECT_EQ(z[p.B], 1);
    EXPECT_EQ(zs[p.B], 1);
    EXPECT_EQ(z[p.C], clip ? 0 : 1);
    EXPECT_EQ(zs[p.C], 0);
    EXPECT_EQ(z[p.D], 0);
    // The profile's Z and M at a radius only A and B cover (r < R - 0.45 misses C, and B's
    // arc), then where A and B both sit: the psi-weighted grain averages of those counts.
    ProfileAccumulator acc(18.0, 22.0, kPi / 2);
    acc.sample(p.w);
    const auto f = acc.fine();
    const auto& r = *f.column("r");
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double pa = cut_angle(r[k], 20.0, 0.5),
                   pb = cut_angle(r[k], std::hypot(20.0, 0.94), 0.45);
      const double pc = cut_angle(r[k], 20.995, 0.5),
                   pd = cut_angle(r[k], std::hypot(20.0, 1.84), 0.4);
      const double den = pa + pb + pc + pd;
      if (!(den > 1e-6)) continue;
      const double zA = clip ? 2 : 3, zC = clip ? 0 : 1;
      EXPECT_NEAR((*f.column("Z"))[k], (zA * pa + pb + zC * pc) / den, 1e-9) << "r = " << r[k];
      const double zc = zA * pa + pb + zC * pc;
      if (zc > 0) { EXPECT_NEAR((*f.column("M"))[k], (pa + pb) / zc, 1e-9) << "r = " << r[k]; }
    }
  }
}

// material.normal = "clipped_e": the clipped law damped so that the contact itself restitutes
// e (e > exp(-2): below, the dashpot would be overdamped; the scene refuses e = 0.1). A head-on impact of two free grains (mu = 0) at dt = tc / 50000 must restitute e; the
// error budget is test_collisions' (first order in dt with a dashpot, 1e-4 rms at this step),
// so the same 1e-3 relative tolerance. The time step keeps the SPEC's tc as unit.
TEST(NormalLaw, ClippedELawRestitutesE) {
  for (double e : {0.2, 0.5}) {
    Scene s = default_scene();
    s.set("scene.type=\"collision\"");
    s.set("material.mu=0");
    s.set("material.e=" + std::to_string(e));
    s.set("material.normal=\"clipped_e\"");
    s.set("run.dt_over_tc=2e-5");
    const WorldConfig cfg = world_config(s);
    EXPECT_TRUE(cfg.clip_normal);
    EXPECT_NEAR(clipped_restitution(cfg.material.e), e, 1e-9 * e);
    World w = build_collision(Collision{}, cfg);
    EXPECT_NEAR(w.smallest_contact_time(), contact_time(1e4, 0.5, e), 1e-12)
        << "tc stays the SPEC's";
    const CollisionResult r = run_collision(w);
    ASSERT_TRUE(r.separated);
    EXPECT_NEAR(r.restitution, e, 1e-3 * e) << "e = " << e;
  }
}

// The key is checked, and the Gear stability gate uses the chosen law's damping: Gear's
// dt_over_tc = 0.02 is within every law's limit, and clipped_e's (near-critical) damping lowers it.
TEST(NormalLaw, SceneKeyAndStabilityGate) {
  Scene s = default_scene();
  s.set_all({"run.integrator=\"gear\"", "run.dt_over_tc=0.02"});
  EXPECT_THROW(s.set("material.normal=\"sticky\""), SceneError);
  EXPECT_THROW(s.set("material.normal=\"clipped_e\""), SceneError) << "e = 0.1 is below exp(-2)";
  EXPECT_EQ(s.normal_law(), NormalLaw::Clipped);
  s.set("material.e=0.2");
  const double clipped = World::max_dt_over_tc(Integrator::Gear, s.material());
  s.set("material.normal=\"unclipped\"");
  EXPECT_FALSE(world_config(s).clip_normal);
  EXPECT_EQ(World::max_dt_over_tc(Integrator::Gear, s.material()),
            clipped); // same damping, same limit
  s.set("material.normal=\"clipped_e\"");
  const double ce = World::max_dt_over_tc(Integrator::Gear, s.material(), s.num("material.e"));
  EXPECT_LT(ce, clipped);
  EXPECT_GT(ce, 0.02);
  EXPECT_THROW(s.set("run.dt_over_tc=" + std::to_string(1.01 * ce)), SceneError);
}

// A shear from a state prepared under another law switches the law of every pair.
TEST(NormalLaw, SwitchingTheLawRedampsEveryPair) {
  Packing p = hand_packing(true);
  const double e_bare = bare_restitution(NormalLaw::ClippedE, 0.2);
  p.w.set_normal_law(true, e_bare);
  EXPECT_DOUBLE_EQ(p.w.config().material.e, e_bare);
  for (const Pair& q : p.w.pairs()) {
    const double mij = 1.0 / (p.w.grains().inv_m[q.i] + p.w.grains().inv_m[q.j]);
    EXPECT_NEAR(q.gn, 2 * damping_ratio(e_bare) * std::sqrt(mij * 1e4), 1e-9 * q.gn);
  }
}
