// The annular cell: wall rings, the periodic seam, the pressure-controlled outer wall, static
// and sheared stresses, and a smoke run of the couette command on the R25 scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include <nlohmann/json.hpp>

#include "sim/annulus.hpp"
#include "sim/checkpoint.hpp"
#include "sim/profiles.hpp"
#include "sim/protocol.hpp"

using namespace couette;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

namespace {
AnnulusSpec small_cell() {
  AnnulusSpec a;
  a.Ri = 10;
  a.sector = 0.25;
  a.n = 200;
  return a;
}

// The small cell compressed frictionless to equilibrium (the prepare command's protocol).
World prepared_small_cell() {
  World w = build_annulus(small_cell(), WorldConfig{});
  Preparation p(w, PrepareParams{});
  while (!p.done()) p.advance(2000);
  return w;
}

double angle_of(double x, double y) {
  double a = std::atan2(y, x);
  return a < 0 ? a + 2 * kPi : a;
}
} // namespace

// Wall rings: neighbours touch exactly (contiguous) all along, across the seam too (through
// the +Theta image of the first grain); flowing grains lie inside the sector between the
// walls without any contact. Distances are exact up to round-off of the bisected scale (1e-9).
TEST(Annulus, WallRingsContiguousAndDepositWithoutContact) {
  for (double sector : {0.25, 1.0}) {
    AnnulusSpec a;
    a.Ri = 25;
    a.sector = sector;
    a.n = sector < 1 ? 1500 : 6000;
    AnnulusLayout lay;
    World w = build_annulus(a, WorldConfig{}, &lay);
    const Grains& g = w.grains();
    const double Theta = a.Theta();
    EXPECT_EQ(w.contact_count(), 0u) << "deposit must be without contact";
    for (std::size_t i = 0; i < g.n_free; ++i) {
      const double th = angle_of(g.x[i], g.y[i]), r = std::hypot(g.x[i], g.y[i]);
      EXPECT_LT(th, Theta);
      EXPECT_GT(r - g.r[i], a.Ri);
      EXPECT_LT(r + g.r[i], lay.Ro_start);
    }
    for (GrainKind kind : {GrainKind::InnerWall, GrainKind::OuterWall}) {
      std::vector<std::size_t> ring;
      for (std::size_t i = g.n_free; i < g.size(); ++i)
        if (g.kind[i] == kind) ring.push_back(i);
      const double R = kind == GrainKind::InnerWall ? a.Ri : lay.Ro_rest;
      ASSERT_GT(ring.size(), 10u);
      for (std::size_t k = 0; k < ring.size(); ++k) {
        const std::size_t i = ring[k], j = ring[(k + 1) % ring.size()];
        double pj = g.wall_phi[j] + (k + 1 == ring.size() ? Theta : 0.0);
        const double chord = 2 * R * std::sin(0.5 * (pj - g.wall_phi[i]));
        EXPECT_NEAR(chord, g.r[i] + g.r[j], 1e-9)
            << (kind == GrainKind::InnerWall ? "inner" : "outer") << " k=" << k;
      }
    }
    EXPECT_NEAR(lay.inner_scale, 1.0, 0.1); // sizes stay within the SPEC's distribution, about
  }
}

// The same pair across the seam (i near theta = Theta, j near 0) and rotated away from it
// gives the same forces, rotated, at every step of a frictional collision with spins: the
// whole trajectories agree to round-off (1e-12 d over 300 steps).
TEST(Annulus, SeamPairGivesTheSameForcesRotated) {
  const double Theta = kPi / 2, R = 20;
  auto make = [&](double) {
    Grains g;
    // i below the seam edge Theta, j just above 0: j's +Theta image stands 0.02 d beyond i's
    // surface, and i moves towards it.
    const double ai = Theta - 0.012, aj = ai + (0.5 + 0.45 + 0.02) / R - Theta;
    g.add(R * std::cos(ai), R * std::sin(ai), 0.5);
    g.add(R * std::cos(aj), R * std::sin(aj), 0.45);
    return g;
  };
  // Seam version: j at angle 0.02 (image at Theta + 0.02). Away version: everything rotated by
  // -Theta/2, j at Theta/2 + 0.02 directly.
  Grains seam = make(0.0);
  Grains away;
  {
    const double c = std::cos(-Theta / 2), s = std::sin(-Theta / 2);
    const double xi = seam.x[0], yi = seam.y[0];
    away.add(c * xi - s * yi, s * xi + c * yi, 0.5);
    const double cj = std::cos(Theta / 2), sj = std::sin(Theta / 2);
    away.add(cj * seam.x[1] - sj * seam.y[1], sj * seam.x[1] + cj * seam.y[1], 0.45);
  }
  // Velocities: i moves towards j along e_theta with a radial part and a spin; j spins back.
  auto set_v = [](Grains& g, double rot) {
    const double c = std::cos(rot), s = std::sin(rot);
    const double vx = -1.0, vy = 0.3; // seam version: i sits near theta = pi/2, e_theta = (-1, 0)
    g.vx[0] = c * vx - s * vy;
    g.vy[0] = s * vx + c * vy;
    g.w[0] = 2.0;
    g.w[1] = -1.0;
  };
  set_v(seam, 0.0);
  set_v(away, -Theta / 2);
  Domain d;
  d.kind = Domain::Kind::Sector;
  d.theta = Theta;
  WorldConfig cfg;
  cfg.sort_every = 0;
  World A(seam, d, cfg), B(away, d, cfg);
  const double c = std::cos(Theta / 2), s = std::sin(Theta / 2);
  int touching_steps = 0;
  for (int k = 0; k < 300; ++k) {
    A.step();
    B.step();
    touching_steps += A.contact_count() > 0;
    ASSERT_EQ(A.contact_count(), B.contact_count());
    // Force on i: A = R(Theta/2) B. Force on j: A's j is B's j rotated by -Theta/2... B's j sits
    // at Theta/2 + 0.02, A's j at 0.02: rotation by -Theta/2.
    const auto& ga = A.grains();
    const auto& gb = B.grains();
    EXPECT_NEAR(ga.fx[0], c * gb.fx[0] - s * gb.fy[0], 1e-9 * (1 + std::fabs(gb.fx[0])));
    EXPECT_NEAR(ga.fy[0], s * gb.fx[0] + c * gb.fy[0], 1e-9 * (1 + std::fabs(gb.fy[0])));
    EXPECT_NEAR(ga.fx[1], c * gb.fx[1] + s * gb.fy[1], 1e-9 * (1 + std::fabs(gb.fx[1])));
    EXPECT_NEAR(ga.fy[1], -s * gb.fx[1] + c * gb.fy[1], 1e-9 * (1 + std::fabs(gb.fy[1])));
    EXPECT_NEAR(ga.tq[0], gb.tq[0], 1e-9 * (1 + std::fabs(gb.tq[0])));
    EXPECT_NEAR(ga.tq[1], gb.tq[1], 1e-9 * (1 + std::fabs(gb.tq[1])));
  }
  EXPECT_GT(touching_steps, 10) << "the pair must actually collide across the seam";
  // Trajectories: A's i equals B's i rotated by +Theta/2, modulo the wrap at rebuilds.
  for (int i = 0; i < 2; ++i) {
    const double xb = A.grains().x[i], yb = A.grains().y[i];
    double xa = c * B.grains().x[i] - s * B.grains().y[i],
           ya = s * B.grains().x[i] + c * B.grains().y[i];
    if (i == 1) {
      xa = c * B.grains().x[i] + s * B.grains().y[i];
      ya = -s * B.grains().x[i] + c * B.grains().y[i];
    }
    // Bring both to [0, Theta) before comparing (each may have wrapped).
    auto wrap = [&](double& x, double& y) {
      double a = std::atan2(y, x);
      const double r = std::hypot(x, y);
      while (a < 0) a += Theta;
      while (a >= Theta) a -= Theta;
      x = r * std::cos(a);
      y = r * std::sin(a);
    };
    double x1 = xb, y1 = yb;
    wrap(x1, y1);
    wrap(xa, ya);
    EXPECT_NEAR(x1, xa, 1e-12 * R);
    EXPECT_NEAR(y1, ya, 1e-12 * R);
  }
}

// Total torque of the internal forces about the centre is zero by construction (the reaction
// across the seam is rotated back): random frictional packing straddling the seam, after
// steps that built tangential histories. Round-off only: 1e-12 of the sum of |torques|.
TEST(Annulus, TotalTorqueOfInternalForcesIsZero) {
  const double Theta = kPi / 3;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  Grains g;
  // Polar grid of spacing 0.85 d with jitter: grains of diameter 0.8-1.2 overlap their
  // neighbours, all along the sector and across both edges.
  for (double r = 12; r < 20; r += 0.85) {
    const int m = static_cast<int>(Theta * r / 0.85);
    for (int k = 0; k < m; ++k) {
      const double a = (k + 0.5) * Theta / m + 0.03 * (u(rng) - 0.5) / r * 0.85;
      const double rr = r + 0.03 * (u(rng) - 0.5);
      g.add(rr * std::cos(a), rr * std::sin(a), 0.4 + 0.2 * u(rng));
    }
  }
  Domain d;
  d.kind = Domain::Kind::Sector;
  d.theta = Theta;
  WorldConfig cfg;
  cfg.max_overlap = 0.5; // the grid overlaps a lot; the check is on the sums
  World w(std::move(g), d, cfg);
  w.run(50);
  w.compute_forces(false);
  int seam = 0;
  for (const auto& p : w.pairs()) seam += p.image && p.touching;
  EXPECT_GT(seam, 5);
  const Grains& gg = w.grains();
  double t = 0, scale = 0;
  for (std::size_t i = 0; i < gg.size(); ++i) {
    const double ti = gg.x[i] * gg.fy[i] - gg.y[i] * gg.fx[i] + gg.tq[i];
    t += ti;
    scale += std::fabs(ti);
  }
  EXPECT_GT(scale, 0);
  EXPECT_NEAR(t, 0.0, 1e-12 * scale);
}

// A grain crossing the seam keeps its contacts' history: the same sticking, loaded pair
// crosses (and is wrapped at a forced rebuild) or stays away from the seam; the tangential
// displacement, forces and trajectory agree to round-off.
TEST(Annulus, GrainCrossingTheSeamKeepsContactHistory) {
  const double Theta = kPi / 2, R = 20;
  auto build = [&](double rot) {
    Grains g;
    // i just below the edge Theta, moving across it; j behind i on the same circle,
    // pressing into it, both spinning so that the contact carries a tangential displacement.
    const double ai = Theta - 0.00001 + rot, aj = ai - 0.948 / R; // i 2e-4 d below the edge
    g.add(R * std::cos(ai), R * std::sin(ai), 0.5);
    g.add(R * std::cos(aj), R * std::sin(aj), 0.45);
    for (int k = 0; k < 2; ++k) {
      const double a = k ? aj : ai;
      const double vt = k ? 1.0 : 0.9; // j catches up with i: they stay pressed a while
      g.vx[k] = -vt * std::sin(a);
      g.vy[k] = vt * std::cos(a);
    }
    g.w[0] = 1.5;
    g.w[1] = 0.5;
    return g;
  };
  Domain d;
  d.kind = Domain::Kind::Sector;
  d.theta = Theta;
  WorldConfig cfg;
  cfg.sort_every = 0;
  World A(build(0.0), d, cfg), B(build(-Theta / 2), d, cfg);
  bool wrapped = false;
  int compared = 0;
  unsigned images_seen = 0;
  for (int k = 0; k < 40; ++k) {
    if (k == 3) {
      // i has crossed theta = Theta: a rebuild wraps it back by -Theta.
      A.invalidate();
      B.invalidate();
    }
    A.step();
    B.step();
    if (A.grains().x[0] > 0 && angle_of(A.grains().x[0], A.grains().y[0]) < 0.1) wrapped = true;
    ASSERT_EQ(A.pairs().size(), 1u);
    ASSERT_EQ(B.pairs().size(), 1u);
    const Pair& pa = A.pairs()[0];
    const Pair& pb = B.pairs()[0];
    ASSERT_EQ(pa.touching, pb.touching);
    images_seen |= 1u << pa.image;
    if (!pa.touching) continue;
    ++compared;
    if (pb.fn > 0) {
      EXPECT_NE(pb.ut, 0.0) << "a loaded contact carries a tangential displacement";
    }
    EXPECT_NEAR(pa.ut, pb.ut, 1e-12 + 1e-9 * std::fabs(pb.ut)) << "step " << k;
    EXPECT_NEAR(pa.fn, pb.fn, 1e-9 * (1 + pb.fn));
    EXPECT_NEAR(pa.ft, pb.ft, 1e-9 * (1 + std::fabs(pb.ft)));
  }
  EXPECT_TRUE(wrapped) << "grain 0 must have crossed the seam and been wrapped";
  EXPECT_NE(images_seen & 1u, 0u);
  EXPECT_NE(images_seen & ~1u, 0u) << "after the wrap the pair must go through a periodic image";
  EXPECT_GT(compared, 5);
}

// On a static packing the outer wall control brings sigma_rr(Ro) back to P within 2 % after
// the wall is displaced inwards (over-compressed) or outwards (released): averages over the
// last 2 time units of 20; the 2 % is the criterion, the relaxation time gp / (kn per
// unit length) is a few steps and the residual is the rattling of a static packing.
TEST(Annulus, OuterWallControlSettlesToP) {
  World base = prepared_small_cell();
  base.set_friction(0.4);
  for (double push : {-0.003, +0.05}) {
    World w = CheckpointIO::deserialize(CheckpointIO::serialize(base, Checkpoint{}), "copy");
    w.walls_mut().Ro += push;
    const auto steps = static_cast<std::uint64_t>(20.0 / w.dt());
    const auto last = static_cast<std::uint64_t>(2.0 / w.dt());
    double sum = 0;
    for (std::uint64_t k = 0; k < steps; ++k) {
      w.step();
      if (k >= steps - last) sum += w.walls().sigma_rr_outer;
    }
    EXPECT_NEAR(sum / last / w.walls().P, 1.0, 0.02) << "push " << push;
  }
}

// Static packing compressed at P, friction on: in the bulk sigma_rr about P, sigma_tt about P,
// sigma_rt about 0 in the sense a static packing allows. One configuration of 200 grains: a
// 3 d bin holds 60-100 grains, so single bins scatter by ~10 % (force chains); the checks are
// on bulk means, except for the torque balance, which holds bin by bin.
// - sigma_rr: radial balance d sigma_rr/dr = (sigma_tt - sigma_rr)/r with sigma_rr(Ro) = P;
//   a radially compressed packing has |sigma_rr - sigma_tt| up to ~0.15 P, so the bulk mean
//   differs from P by at most 0.15 ln(Ro/Ri) / 2 ~ 5 %.
// - sigma_tt: that anisotropy: bulk mean within 15 % of P.
// - sigma_rt: no shear can grow in a packing at rest, but a frictionless packing between rough
//   walls locks in a random residual shear from its compression (|S| up to ~0.18 P for this
//   cell over seeds 1-5: the quasi-static yield of frictionless disks plus wall interlocking);
//   the profile must carry exactly the torque the inner wall measures, r^2 sigma_rt = S Ri^2
//   within 0.02 P in every bin, and stay below 0.25 sigma_rr.
TEST(Annulus, StaticPackingStresses) {
  World w = prepared_small_cell();
  ShearParams sp;
  sp.V_theta = 0;
  sp.fixed_steps = 6000;
  sp.samples = 30;
  ShearRun run(w, sp);
  while (!run.done()) run.advance(1000);
  EXPECT_LT(w.kinetic_energy() / w.grains().n_free, 1e-6);
  const auto res = run.result();
  const auto& r = *res.smooth.column("r");
  const auto& srr = *res.smooth.column("sigma_rr");
  const auto& stt = *res.smooth.column("sigma_tt");
  const auto& srt = *res.smooth.column("sigma_rt");
  const double Ri = w.walls().Ri, Ro = w.walls().Ro, S = run.S_mean();
  double mrr = 0, mtt = 0;
  int nb = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (r[k] < Ri + 2 || r[k] > Ro - 2) continue;
    ++nb;
    mrr += srr[k];
    mtt += stt[k];
    EXPECT_NEAR(srt[k] * (r[k] / Ri) * (r[k] / Ri), S, 0.02) << "r = " << r[k];
    EXPECT_LT(std::fabs(srt[k]), 0.25 * srr[k]) << "r = " << r[k];
  }
  ASSERT_GE(nb, 8);
  EXPECT_NEAR(mrr / nb, 1.0, 0.05);
  EXPECT_NEAR(mtt / nb, 1.0, 0.15);
  EXPECT_NEAR(res.analysis.sigma_rr_mean, mrr / nb, 1e-12);
}

// Short sheared run of the small cell: the wall shear stress from the inner-wall torque and
// the profile's sigma_rt extrapolated to Ri along the stress balance agree within 10 % (the
// torque is averaged every step, the profile over 50 samples of a 200-grain cell whose
// r^2 sigma_rt scatters by ~5-10 % about its mean), and r^2 sigma_rt is flat within 15 %.
TEST(Annulus, TorqueShearStressMatchesProfile) {
  World w = prepared_small_cell();
  ShearParams sp;
  sp.V_theta = 1.0;
  sp.transient_travel = 20;
  sp.measure_travel = 20;
  sp.samples = 50;
  ShearRun run(w, sp);
  while (!run.done()) run.advance(2000);
  const auto res = run.result();
  EXPECT_GT(run.S_mean(), 0.2); // sheared at V = 1 the wall stress is well above the static one
  EXPECT_NEAR(res.analysis.S_profile / run.S_mean(), 1.0, 0.10);
  EXPECT_LT(res.analysis.S_profile_spread, 0.15);
  EXPECT_NEAR(res.analysis.sigma_rr_mean, 1.0, 0.15);
}

#ifdef COUETTE_EXE
namespace {
int run_cli(const std::string& args, const std::string& log) {
  const std::string cmd = std::string(COUETTE_EXE) + " " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
} // namespace

// CI smoke run: the R25 scene prepared fresh, then a few thousand steps of shear; every output
// file is there with the columns and finite values; summary.json has the additions.
TEST(AnnulusCli, SmokeRunOfR25WritesAllFiles) {
  const fs::path dir = fs::temp_directory_path() / ("couette_smoke_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string scene = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/couette_R25.toml";
  ASSERT_EQ(run_cli("run " + scene + " --steps 3000 --quiet --out " + dir.string(),
                    (dir.string() + ".log")),
            0)
      << slurp(dir.string() + ".log");
  for (const char* f : {"prepared.ckpt", "final.ckpt", "profiles.csv", "profiles_fine.csv",
                        "law.csv", "summary.json", "reference.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string cols =
      "r,nu,v_theta,v_r,omega,sigma_rr,sigma_tt,sigma_rt,Z,M,dv_theta,dv_r,domega,gamma_dot,I,mu_"
      "eff";
  for (const char* f : {"profiles.csv", "profiles_fine.csv"}) {
    std::ifstream in(dir / f);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, cols) << f;
    const auto p = read_csv((dir / f).string());
    ASSERT_GT(p.columns[0].size(), 20u) << f;
    for (const auto& c : p.columns)
      for (double v : c) EXPECT_TRUE(std::isfinite(v)) << f;
  }
  {
    std::ifstream in(dir / "law.csv");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "I,mu_eff,nu,Z,M,dv_theta_over_gamma_dot");
  }
  const auto j = nlohmann::json::parse(slurp((dir / "summary.json").string()));
  for (const char* k : {"V_theta", "R_i", "R_o_mean", "sector", "S", "S_profile", "samples",
                        "wall_travel", "lambda_loc", "mu_min", "b", "nu_max", "a", "fit"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["samples"], 200);
  EXPECT_EQ(j["n_grains"], 1500);
  EXPECT_TRUE(j["fit"].contains("points") && j["fit"].contains("I_range") &&
              j["fit"].contains("r_range"));
  // Continuing from the run's checkpoint works; a foreign or truncated file is bad input (2).
  const fs::path more = dir / "more";
  EXPECT_EQ(run_cli("run " + scene + " --from " + (dir / "final.ckpt").string() +
                        " --steps 200 --quiet --out " + more.string(),
                    dir.string() + ".log2"),
            0)
      << slurp(dir.string() + ".log2");
  EXPECT_EQ(run_cli("run " + scene + " --from " + (dir / "summary.json").string() +
                        " --quiet --out " + more.string(),
                    dir.string() + ".log3"),
            2);
  const std::string msg = slurp(dir.string() + ".log3");
  EXPECT_NE(msg.find("not a couette checkpoint"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  {
    const std::string full = slurp((dir / "final.ckpt").string());
    std::ofstream((dir / "cut.ckpt"), std::ios::binary) << full.substr(0, full.size() / 2);
  }
  EXPECT_EQ(run_cli("run " + scene + " --from " + (dir / "cut.ckpt").string() + " --quiet --out " +
                        more.string(),
                    dir.string() + ".log4"),
            2);
  EXPECT_NE(slurp(dir.string() + ".log4").find("truncated"), std::string::npos);
  // A scene that disagrees with the checkpoint's geometry is refused too.
  EXPECT_EQ(run_cli("run " + scene + " --set cell.n=1400 --from " + (dir / "final.ckpt").string() +
                        " --quiet --out " + more.string(),
                    dir.string() + ".log5"),
            2);
  fs::remove_all(dir);
  for (const char* s : {".log", ".log2", ".log3", ".log4", ".log5"}) fs::remove(dir.string() + s);
}
#endif
