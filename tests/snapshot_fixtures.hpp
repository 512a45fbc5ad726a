#pragma once
// Hand-made snapshots for the render and structure tests, benchmarks and preview pictures:
// grains and contacts placed by hand (stars of known order), and an annular sector filled with
// grains on jittered rings, a velocity that decays away from the inner wall, and contacts
// between close neighbours (looks like a sheared cell; is not physics).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <unordered_map>
#include <vector>

#include "sim/snapshot.hpp"

namespace couette::fixtures {

inline void add_grain(Snapshot& s, double x, double y, double r, GrainKind k) {
  s.x.push_back(float(x));
  s.y.push_back(float(y));
  s.r.push_back(float(r));
  s.vx.push_back(0);
  s.vy.push_back(0);
  s.spin.push_back(0);
  s.kind.push_back(k);
  s.sliding_fraction.push_back(0);
}

// A contact of unit normal force between grains i and j, drawn centre to centre.
inline void bond(Snapshot& s, std::uint32_t i, std::uint32_t j) {
  SnapshotContact c{};
  c.x0 = s.x[i];
  c.y0 = s.y[i];
  c.x1 = s.x[j];
  c.y1 = s.y[j];
  c.i = i;
  c.j = j;
  c.fn = 1;
  s.contacts.push_back(c);
}

// A free grain at (cx, cy) bonded to n free neighbours at unit distance, at angles
// phase + 2 pi k / n: |psi_6| of its centre is 1 for n = 6 and 0 for n = 4. Diameter-1 grains.
inline void add_star(Snapshot& s, double cx, double cy, int n, double phase) {
  const auto c = std::uint32_t(s.x.size());
  add_grain(s, cx, cy, 0.5, GrainKind::Free);
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * std::numbers::pi * k / n;
    add_grain(s, cx + std::cos(a), cy + std::sin(a), 0.5, GrainKind::Free);
    bond(s, c, std::uint32_t(s.x.size() - 1));
  }
}

// Ri: inner radius; sector = Theta / 2pi. R25: synthetic_annulus(25, 0.25) has ~1500 grains,
// R200: synthetic_annulus(200, 1.0/24) ~15700.
inline Snapshot synthetic_annulus(double Ri, double sector, double V = 1.0, unsigned seed = 7) {
  Snapshot s;
  s.annular = true;
  s.Ri = Ri;
  s.Ro = 2 * Ri;
  s.sector = sector;
  s.V_theta = V;
  s.P = 1;
  s.mu = 0.4;
  s.time = 812.5;
  s.wall_travel = 812.5 * V;
  s.S = 0.55;
  s.phase = "measuring";
  const double Theta = 2 * std::numbers::pi * sector;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  auto diameter = [&] { return 0.8 + 0.4 * U(rng); };

  // Walls: contiguous grains on r = Ri and r = Ro.
  for (double R : {s.Ri, s.Ro}) {
    double a = 0;
    while (a < Theta - 0.3 / R) {
      const double d = diameter();
      add_grain(s, R * std::cos(a + 0.5 * d / R), R * std::sin(a + 0.5 * d / R), 0.5 * d,
                R == s.Ri ? GrainKind::InnerWall : GrainKind::OuterWall);
      a += d / R;
    }
  }
  // Free grains on rings 0.87 d apart, jittered.
  const std::size_t first_free = s.x.size();
  for (double r = Ri + 1.0; r < s.Ro - 0.9; r += 0.87) {
    const int n = int(std::floor(r * Theta / 1.0));
    for (int k = 0; k < n; ++k) {
      const double a = (k + 0.5 + 0.25 * (U(rng) - 0.5)) * Theta / n;
      const double rr = r + 0.1 * (U(rng) - 0.5);
      add_grain(s, rr * std::cos(a), rr * std::sin(a), 0.5 * diameter(), GrainKind::Free);
    }
  }
  // Kinematics: v_theta = V exp(-(r - Ri)/4), spin about -gamma_dot/2, plus noise.
  std::normal_distribution<double> N(0, 1);
  for (std::size_t i = first_free; i < s.x.size(); ++i) {
    const double r = std::hypot(s.x[i], s.y[i]);
    const double vt = V * std::exp(-(r - Ri) / 4.0) * (1 + 0.15 * N(rng));
    const double ex = -s.y[i] / r, ey = s.x[i] / r;
    s.vx[i] = float(vt * ex + 0.02 * V * N(rng));
    s.vy[i] = float(vt * ey + 0.02 * V * N(rng));
    s.spin[i] = float(-0.5 * V / 4.0 * std::exp(-(r - Ri) / 4.0) + 0.05 * V * N(rng));
  }
  // Contacts between grains closer than the sum of radii plus a small gap (grid hash).
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  auto key = [](int a, int b) { return (std::int64_t(a) << 32) ^ std::int64_t(std::uint32_t(b)); };
  for (std::uint32_t i = 0; i < s.x.size(); ++i)
    grid[key(int(std::floor(s.x[i] / 1.3)), int(std::floor(s.y[i] / 1.3)))].push_back(i);
  std::vector<int> contacts(s.x.size(), 0), sliding(s.x.size(), 0);
  std::exponential_distribution<double> E(1.0);
  for (std::uint32_t i = 0; i < s.x.size(); ++i) {
    const int cx = int(std::floor(s.x[i] / 1.3)), cy = int(std::floor(s.y[i] / 1.3));
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (std::uint32_t j : it->second) {
          if (j <= i) continue;
          if (s.kind[i] != GrainKind::Free && s.kind[j] != GrainKind::Free) continue;
          const double d = std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
          if (d > s.r[i] + s.r[j] + 0.12) continue;
          SnapshotContact c{};
          c.x0 = s.x[i];
          c.y0 = s.y[i];
          c.x1 = s.x[j];
          c.y1 = s.y[j];
          const double rm = 0.5 * (std::hypot(s.x[i], s.y[i]) + std::hypot(s.x[j], s.y[j]));
          // Stronger near the inner wall, exponential spread (as measured force distributions).
          c.fn = float(E(rng) * (Ri / rm) * (Ri / rm));
          c.mobilised = float(std::min(1.0, U(rng) * (1.0 + std::exp(-(rm - Ri) / 5.0))));
          c.sliding = c.mobilised >= 1.0f;
          c.ft = float(c.mobilised * s.mu * c.fn);
          c.i = i;
          c.j = j;
          s.contacts.push_back(c);
          ++contacts[i], ++contacts[j];
          if (c.sliding) ++sliding[i], ++sliding[j];
        }
      }
  }
  for (std::size_t i = 0; i < s.x.size(); ++i)
    s.sliding_fraction[i] = contacts[i] ? float(sliding[i]) / float(contacts[i]) : 0.0f;

  // Profiles on 1 d bins (smooth), 0.25 d bins (fine), and the reference relations.
  auto& p = s.profiles;
  p.names = {"r", "nu", "v_theta", "sigma_rr", "sigma_rt", "Z", "M", "I", "mu_eff"};
  p.columns.assign(p.names.size(), {});
  p.samples = 120;
  for (double r = Ri + 0.5; r < s.Ro; r += 1.0) {
    const double x = r - Ri;
    const double v = V * std::exp(-x / 4.0);
    const double gd = v / 4.0 - 0.0 * v / r;
    const double srt = s.S * (Ri / r) * (Ri / r);
    const double I = gd / 1.0;
    const std::vector<double> row = {r,
                                     0.80 + 0.03 * (1 - std::exp(-x / 3)),
                                     v,
                                     1.0 + 0.02 * std::sin(x),
                                     srt,
                                     3.2 + 0.5 * (1 - std::exp(-x / 4)),
                                     0.3 * std::exp(-x / 5),
                                     I,
                                     srt / 1.0};
    for (std::size_t k = 0; k < row.size(); ++k) p.columns[k].push_back(row[k]);
  }
  auto& f = s.profiles_fine;
  f.names = {"r", "nu"};
  f.columns.assign(2, {});
  for (double r = Ri + 0.125; r < s.Ro; r += 0.25) {
    const double x = r - Ri;
    f.columns[0].push_back(r);
    f.columns[1].push_back(0.82 + 0.25 * std::exp(-x / 2.5) *
                                      std::cos(2 * std::numbers::pi * (x - 0.5) / 0.9));
  }
  auto& ref = s.reference;
  ref.names = {"r", "v_theta", "sigma_rt"};
  ref.columns.assign(3, {});
  for (double r = Ri; r <= s.Ro; r += 0.5) {
    ref.columns[0].push_back(r);
    ref.columns[1].push_back(V * 0.9 * std::exp(-(r - Ri) / 4.5));
    ref.columns[2].push_back(s.S * (Ri / r) * (Ri / r));
  }
  return s;
}

} // namespace couette::fixtures
