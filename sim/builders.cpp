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
  // Triangular lattice of nx x ny sites, spacing a, rows a sqrt(3)/2 apart. ny is even so that
  // the lattice also closes across a periodic boundary in y (rows alternate their offset); among
  // the layouts with a box aspect in [2/3, 3/2], the one with the fewest sites (then the aspect
  // closest to 1), since the spacing shrinks as the sites outnumber the grains. The spacing is
  // the one that gives the solid fraction phi on the whole box; it clears the largest grain up to
  // phi of about 0.6.
  const double row = std::sqrt(3.0) / 2;
  std::size_t nx = b.n, ny = 2;
  double best_aspect = 1e300;
  for (std::size_t cy = 2; cy <= 2 * b.n + 2; cy += 2) {
    const std::size_t cx = (b.n + cy - 1) / cy;
    const double aspect = static_cast<double>(cx) / (static_cast<double>(cy) * row);
    if (aspect < 2.0 / 3.0) break;
    if (aspect > 1.5) continue;
    const double off = std::fabs(std::log(aspect));
    if (cx * cy < nx * ny || (cx * cy == nx * ny && off < best_aspect)) {
      nx = cx;
      ny = cy;
      best_aspect = off;
    }
  }
  const double a = std::sqrt(area / b.phi / (static_cast<double>(nx * ny) * row));
  Lx = nx * a;
  Ly = ny * a * row;
  const double ax = a, ay = a * row;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Grains g;
  double px = 0, py = 0;
  for (std::size_t k = 0; k < b.n; ++k) {
    const std::size_t ix = k % nx, iy = k / nx;
    const double gap = std::max(0.0, a - b.d_max) * 0.5;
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
  // It is set back along its own velocity from the touching position (-(d1 + d2)/2, 0), so that
  // the contact closes there, with n = +x: the impact angle at contact is exactly collision.angle
  // (set back along x only, an oblique grain would meet the target off the x axis, at a larger
  // angle, and miss it altogether near 90 degrees).
  const double gap = 1e-3 * (c.d1 + c.d2);
  const double a = c.angle_deg * std::numbers::pi / 180.0;
  const std::size_t i = g.add(-(c.d1 + c.d2) / 2 - gap, -gap * std::tan(a), c.d1 / 2);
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
