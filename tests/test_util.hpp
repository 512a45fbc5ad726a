#pragma once
// Small helpers shared by the DEM-core verification tests.
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "sim/builders.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::testing {

inline const char* name(Integrator i) { return to_string(i); }

// Names the cases of a suite over (integrator, restitution): "gear_e1" for Gear at e = 0.1.
inline constexpr auto integrator_and_e_name = [](const auto& info) {
  return std::string(to_string(std::get<0>(info.param))) + "_e" +
         std::to_string(static_cast<int>(std::lround(std::get<1>(info.param) * 10)));
};

#ifdef COUETTE_SOURCE_DIR
// The R25 scene shrunk to a cell small enough to prepare in about a second (a fraction of one
// without ThreadSanitizer): Ri = 8 d, 120 grains.
inline Scene small_cell() {
  Scene s = load_scene(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/couette_R25.toml");
  s.set("cell.Ri=8");
  s.set("cell.n=120");
  return s;
}
#endif

// A world with the given free grains {x, y, radius} in a periodic sector of angle Theta (no walls).
inline World sector_world(const std::vector<std::array<double, 3>>& xyr, double Theta,
                          double mu = 0.4) {
  Grains g;
  for (const auto& p : xyr) g.add(p[0], p[1], p[2]);
  Domain d;
  d.kind = Domain::Kind::Sector;
  d.theta = Theta;
  WorldConfig c;
  c.material.mu = mu;
  c.sort_every = 0;
  return World(std::move(g), d, c);
}

// Least-squares slope of log(y) against log(x).
inline double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double lx = std::log(x[k]), ly = std::log(y[k]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// The free damped oscillator of the unclipped law, h(0) = 0, dh/dt(0) = v0 (approach speed):
// h = v0/wd exp(-zeta w0 t) sin(wd t).
struct DampedContact {
  double w0, zeta, v0;
  double wd() const { return w0 * std::sqrt(1 - zeta * zeta); }
  double h(double t) const { return v0 / wd() * std::exp(-zeta * w0 * t) * std::sin(wd() * t); }
  double hdot(double t) const {
    return v0 * std::exp(-zeta * w0 * t) *
           (std::cos(wd() * t) - zeta * w0 / wd() * std::sin(wd() * t));
  }
};

} // namespace couette::testing
