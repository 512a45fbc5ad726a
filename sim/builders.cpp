#include "sim/builders.hpp"

#include <cmath>
#include <numbers>

namespace couette {

WorldConfig world_config(const Scene& s) {
  WorldConfig c;
  c.material = s.material();
  c.integrator = s.integrator();
  c.dt_over_tc = s.num("run.dt_over_tc");
  c.skin = s.num("run.skin");
  c.max_overlap = s.num("run.max_overlap");
  c.sort_every = static_cast<int>(s.integer("run.sort_every"));
  return c;
}

double random_diameter(std::mt19937_64& rng, double d_min, double d_max) {
  return std::uniform_real_distribution<double>(d_min, d_max)(rng);
}

Grains box_grains(const BoxSpec& b, double& Lx, double& Ly) {
  std::mt19937_64 rng(b.seed);
  std::vector<double> d(b.n);
  double area = 0;
  for (auto& di : d) {
    di = random_diameter(rng, b.d_min, b.d_max);
    area += std::numbers::pi * di * di / 4;
  }
  // Triangular lattice of nx x ny sites in a box of aspect close to 1.
  const double L = std::sqrt(area / b.phi);
  const auto nx = static_cast<std::size_t>(std::ceil(std::sqrt(b.n * 2 / std::sqrt(3.0))));
  const std::size_t ny = (b.n + nx - 1) / nx;
  Lx = L;
  Ly = area / b.phi / L;
  const double ax = Lx / nx, ay = Ly / ny;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Grains g;
  double px = 0, py = 0;
  for (std::size_t k = 0; k < b.n; ++k) {
    const std::size_t ix = k % nx, iy = k / nx;
    const double gap = std::max(0.0, std::min(ax, ay) - b.d_max) * 0.5;
    const double x = (ix + 0.5 + (iy % 2 ? 0.25 : -0.25)) * ax + gap * 0.5 * unit(rng);
    const double y = (iy + 0.5) * ay + gap * 0.5 * unit(rng);
    const std::size_t i = g.add(x, y, d[k] / 2);
    g.vx[i] = b.speed * gauss(rng) / std::sqrt(2.0);
    g.vy[i] = b.speed * gauss(rng) / std::sqrt(2.0);
    g.w[i] = b.spin * gauss(rng);
    px += g.m[i] * g.vx[i];
    py += g.m[i] * g.vy[i];
  }
  double mt = 0;
  for (std::size_t i = 0; i < g.size(); ++i) mt += g.m[i];
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.vx[i] -= px / mt;
    g.vy[i] -= py / mt;
  }
  return g;
}

World build_box(const Scene& s) {
  BoxSpec b;
  b.n = static_cast<std::size_t>(s.integer("grains.n"));
  b.phi = s.num("box.phi");
  b.d_min = s.num("grains.d_min");
  b.d_max = s.num("grains.d_max");
  b.speed = s.num("box.speed");
  b.spin = s.num("box.spin");
  b.seed = static_cast<std::uint64_t>(s.integer("grains.seed"));
  double Lx, Ly;
  Grains g = box_grains(b, Lx, Ly);
  Domain dom;
  if (s.flag("box.periodic")) {
    dom.kind = Domain::Kind::PeriodicBox;
    dom.Lx = Lx;
    dom.Ly = Ly;
  }
  return World(std::move(g), dom, world_config(s));
}

Collision collision_spec(const Scene& s) {
  Collision c;
  c.speed = s.num("collision.speed");
  c.angle_deg = s.num("collision.angle");
  c.spin = s.num("collision.spin");
  c.d1 = s.num("collision.d1");
  c.d2 = s.num("collision.d2");
  c.wall_target = s.str("collision.target") == "wall";
  return c;
}

World build_collision(const Collision& c, const WorldConfig& cfg) {
  Grains g;
  // The incoming grain starts just out of reach, moving along +x (normal) and +y (tangential).
  const double gap = 1e-3 * (c.d1 + c.d2);
  const double a = c.angle_deg * std::numbers::pi / 180.0;
  const std::size_t i = g.add(-(c.d1 + c.d2) / 2 - gap, 0.0, c.d1 / 2);
  g.vx[i] = c.speed * std::cos(a);
  g.vy[i] = c.speed * std::sin(a);
  g.w[i] = c.spin;
  g.add(0.0, 0.0, c.d2 / 2, c.wall_target ? GrainKind::InnerWall : GrainKind::Free);
  return World(std::move(g), Domain{}, cfg);
}

World build_collision(const Scene& s) { return build_collision(collision_spec(s), world_config(s)); }

CollisionResult run_collision(World& w, std::uint64_t max_steps) {
  CollisionResult res;
  const Grains& g = w.grains();
  const double mu = w.config().material.mu;
  // Relative normal and contact-point tangential velocities of grain 0 with respect to 1, on
  // the current line of centres (n from 0 to 1, t = n rotated by +90 degrees).
  auto relative = [&](double& vn, double& vt) {
    const double dx = g.x[1] - g.x[0], dy = g.y[1] - g.y[0];
    const double dist = std::hypot(dx, dy), nx = dx / dist, ny = dy / dist;
    const double dvx = g.vx[0] - g.vx[1], dvy = g.vy[0] - g.vy[1];
    vn = dvx * nx + dvy * ny;
    vt = -dvx * ny + dvy * nx + g.w[0] * g.r[0] + g.w[1] * g.r[1];
  };
  double vn0, vt0;
  relative(vn0, vt0);
  if (max_steps == 0) max_steps = static_cast<std::uint64_t>(200.0 * w.smallest_contact_time() / w.dt()) + 1000;
  bool touched = false;
  double t_first = 0, t_last = 0;
  for (std::uint64_t k = 0; k < max_steps; ++k) {
    w.step();
    ++res.steps;
    const auto& pairs = w.pairs();
    const bool touching = !pairs.empty() && pairs[0].touching;
    if (touching) {
      if (!touched) t_first = w.time() - w.dt();
      touched = true;
      t_last = w.time();
      const auto& p = pairs[0];
      if (mu > 0 && p.fn > 0) res.max_ft_over_mu_fn = std::max(res.max_ft_over_mu_fn, std::fabs(p.ft) / (mu * p.fn));
    } else if (touched) {
      res.separated = true;
      break;
    }
  }
  double vn1, vt1;
  relative(vn1, vt1);
  res.restitution = vn0 != 0 ? -vn1 / vn0 : 0;
  res.tangential_restitution = vt0 != 0 ? -vt1 / vt0 : 0;
  res.rebound_spin = g.w[0];
  res.vt_after = g.vy[0];
  // The contact spans from the step before the first overlap to the last step with one;
  // the half step on each side is the resolution of the measurement.
  res.contact_duration = touched ? t_last - t_first : 0;
  return res;
}

} // namespace couette
