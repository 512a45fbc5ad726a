#include "sim/annulus.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "sim/builders.hpp"

namespace couette {

double AnnulusSpec::Theta() const { return 2.0 * std::numbers::pi * sector; }

AnnulusSpec annulus_spec(const Scene& s) {
  AnnulusSpec a;
  a.Ri = s.num("cell.Ri");
  a.sector = s.num("cell.sector");
  a.Ro_over_Ri = s.num("cell.Ro_over_Ri");
  a.n = static_cast<std::size_t>(s.integer("cell.n"));
  a.d_min = s.num("grains.d_min");
  a.d_max = s.num("grains.d_max");
  a.seed = static_cast<std::uint64_t>(s.integer("grains.seed"));
  a.V_theta = s.num("drive.V_theta");
  a.P = s.num("drive.P");
  a.gp = s.num("drive.gp");
  return a;
}

namespace {
// Angle subtended on the circle of radius R by a chord of length c.
double chord_angle(double c, double R) { return 2.0 * std::asin(std::min(1.0, c / (2.0 * R))); }

double ring_angle(const std::vector<double>& d, double s, double R) {
  double a = 0;
  for (std::size_t k = 0; k < d.size(); ++k)
    a += chord_angle(s * 0.5 * (d[k] + d[(k + 1) % d.size()]), R);
  return a;
}
} // namespace

std::vector<double> contiguous_ring(double R, double Theta, double d_min, double d_max,
                                    std::uint64_t seed, std::vector<double>& phi, double& scale) {
  std::mt19937_64 rng(seed);
  const double d_mean = 0.5 * (d_min + d_max);
  const auto m = static_cast<std::size_t>(std::max(2.0, std::round(Theta * R / d_mean)));
  std::vector<double> d(m);
  for (auto& x : d) x = random_diameter(rng, d_min, d_max);
  // The ring angle grows monotonically with the scale: bisection to round-off. The closed ring
  // (the last grain touches the first one's image across the seam) is what makes it contiguous.
  double lo = 0.5, hi = 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ring_angle(d, mid, R) < Theta ? lo : hi) = mid;
  }
  scale = 0.5 * (lo + hi);
  for (auto& x : d) x *= scale;
  phi.assign(m, 0.0);
  phi[0] = 0.5 * chord_angle(0.5 * (d[m - 1] + d[0]), R);
  for (std::size_t k = 1; k < m; ++k) phi[k] = phi[k - 1] + chord_angle(0.5 * (d[k - 1] + d[k]), R);
  return d;
}

namespace {
struct Placed {
  double r, phi, d;
};

// Flowing grains on rings of radial spacing d_max + gap from r_ring outwards, each ring filled
// with the grains' own diameters plus a gap between neighbours (also across the seam): no contact
// anywhere, at rest. Leaves r_ring at the last ring's radius.
std::vector<Placed> place_flowing(const AnnulusSpec& a, double Theta, double gap, double& r_ring) {
  std::mt19937_64 rng(a.seed * 3 + 303);
  std::vector<double> d(a.n);
  for (auto& x : d) x = random_diameter(rng, a.d_min, a.d_max);
  std::vector<Placed> placed;
  placed.reserve(a.n);
  std::size_t next = 0;
  while (next < a.n) {
    // Greedy fill of one ring, then spread the leftover angle evenly over its gaps.
    std::size_t q = 0;
    double used = 0;
    while (next + q < a.n) {
      const double dk = d[next + q];
      const double step = q == 0 ? 0.0 : chord_angle(0.5 * (d[next + q - 1] + dk) + gap, r_ring);
      const double close =
          chord_angle(0.5 * (dk + d[next]) + gap, r_ring); // back to the first across the seam
      if (q > 0 && used + step + close > Theta) break;
      if (q == 0 && close > Theta) break; // a ring too small for even one grain (tiny Theta)
      used += step;
      ++q;
    }
    if (q == 0) throw SceneError("cell.sector: the sector is too narrow to hold a grain");
    const double close = chord_angle(0.5 * (d[next + q - 1] + d[next]) + gap, r_ring);
    const double spare = (Theta - used - close) / static_cast<double>(q);
    double ang = 0.5 * (close + spare);
    for (std::size_t k = 0; k < q; ++k) {
      if (k) ang += chord_angle(0.5 * (d[next + k - 1] + d[next + k]) + gap, r_ring) + spare;
      placed.push_back({r_ring, ang, d[next + k]});
    }
    next += q;
    if (next < a.n) r_ring += a.d_max + gap;
  }
  return placed;
}

// The outer ring is contiguous at Ro_rest; opened out to Ro_start its grains part a little.
// The smallest flowing grain must not slip through: keep every opening below d_min / 2.
void check_outer_ring(const AnnulusSpec& a, const std::vector<double>& d_out,
                      const std::vector<double>& phi_out, double Theta, double Ro_start,
                      double Ro_rest) {
  double widest = 0;
  for (std::size_t k = 0; k < d_out.size(); ++k) {
    const std::size_t k1 = (k + 1) % d_out.size();
    const double dphi = k1 ? phi_out[k1] - phi_out[k] : phi_out[0] + Theta - phi_out[k];
    widest = std::max(widest, 2 * Ro_start * std::sin(0.5 * dphi) - 0.5 * (d_out[k] + d_out[k1]));
  }
  if (widest > 0.5 * a.d_min) {
    std::ostringstream os;
    os << "cell.n: " << a.n << " grains deposited without contact reach r = " << Ro_start
       << ", too far beyond the outer wall's rest radius cell.Ro_over_Ri * cell.Ri = " << Ro_rest
       << " for the wall to hold them; lower cell.n or raise cell.Ro_over_Ri";
    throw SceneError(os.str());
  }
}

void add_wall_ring(Grains& g, double r, const std::vector<double>& d,
                   const std::vector<double>& phi, GrainKind kind) {
  for (std::size_t k = 0; k < d.size(); ++k) {
    const std::size_t i = g.add(r * std::cos(phi[k]), r * std::sin(phi[k]), 0.5 * d[k], kind);
    g.wall_phi[i] = phi[k];
  }
}

Walls annulus_walls(const AnnulusSpec& a, double Ro_start) {
  Walls w;
  w.present = true;
  w.Ri = a.Ri;
  w.Ro = Ro_start;
  w.Omega = a.V_theta / a.Ri;
  w.P = a.P;
  w.gp = a.gp;
  w.pressure_control = true;
  return w;
}
} // namespace

World build_annulus(const AnnulusSpec& a, const WorldConfig& cfg, AnnulusLayout* layout) {
  const double Theta = a.Theta();
  const double Ro_rest = a.Ro_over_Ri * a.Ri;
  std::vector<double> phi_in, phi_out;
  double s_in = 1, s_out = 1;
  const auto d_in = contiguous_ring(a.Ri, Theta, a.d_min, a.d_max, a.seed * 3 + 101, phi_in, s_in);
  const auto d_out =
      contiguous_ring(Ro_rest, Theta, a.d_min, a.d_max, a.seed * 3 + 202, phi_out, s_out);
  // The gap only has to clear round-off; the smaller it is, the less compression is needed.
  const double gap = 0.04 * a.d_min;
  double r_ring = a.Ri + 0.5 * s_in * a.d_max + 0.5 * a.d_max + gap;
  const std::vector<Placed> placed = place_flowing(a, Theta, gap, r_ring);
  double Ro_start = r_ring + 0.5 * a.d_max + 0.5 * s_out * a.d_max + gap;
  if (Ro_start < Ro_rest) Ro_start = Ro_rest;
  check_outer_ring(a, d_out, phi_out, Theta, Ro_start, Ro_rest);

  Grains g;
  double area = 0;
  for (const auto& p : placed) {
    g.add(p.r * std::cos(p.phi), p.r * std::sin(p.phi), 0.5 * p.d);
    area += 0.25 * std::numbers::pi * p.d * p.d;
  }
  add_wall_ring(g, a.Ri, d_in, phi_in, GrainKind::InnerWall);
  add_wall_ring(g, Ro_start, d_out, phi_out, GrainKind::OuterWall);
  Domain dom;
  dom.kind = Domain::Kind::Sector;
  dom.theta = Theta;
  if (layout) {
    layout->Theta = Theta;
    layout->Ro_rest = Ro_rest;
    layout->Ro_start = Ro_start;
    layout->inner_scale = s_in;
    layout->outer_scale = s_out;
    layout->inner_grains = d_in.size();
    layout->outer_grains = d_out.size();
    layout->deposit_fraction =
        area / (0.5 * Theta * ((Ro_start - 0.5) * (Ro_start - 0.5) - (a.Ri + 0.5) * (a.Ri + 0.5)));
  }
  return World(std::move(g), dom, cfg, annulus_walls(a, Ro_start));
}

World build_annulus(const Scene& s, AnnulusLayout* layout) {
  try {
    return build_annulus(annulus_spec(s), world_config(s), layout);
  } catch (const SceneError& e) {
    // The geometry's reasons name the key; the file they came from is the scene's.
    if (s.source.empty() || std::string(e.what()).rfind(s.source, 0) == 0) throw;
    throw SceneError(s.source + ": " + e.what());
  }
}

} // namespace couette
