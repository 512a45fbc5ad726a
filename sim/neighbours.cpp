// Neighbour maintenance of World: periodic wrapping, renumbering along the cells, and the
// O(n) cell-list build of the Verlet pair list that carries contact histories across builds.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/world.hpp"

namespace couette {

namespace {
struct Point {
  double x, y;
  std::uint32_t src;
  std::uint8_t image;
};

// Distance from p to the half-line from the origin along angle a.
double distance_to_ray(double px, double py, double a) {
  const double ux = std::cos(a), uy = std::sin(a);
  const double along = px * ux + py * uy;
  if (along < 0) return std::hypot(px, py);
  return std::abs(px * uy - py * ux);
}

struct Grid {
  double x0 = 0, y0 = 0, cs = 1;
  int nx = 1, ny = 1;
  std::vector<std::uint32_t> start, order;

  int cell_x(double x) const { return std::clamp(static_cast<int>((x - x0) / cs), 0, nx - 1); }
  int cell_y(double y) const { return std::clamp(static_cast<int>((y - y0) / cs), 0, ny - 1); }

  void build(const std::vector<Point>& pts, double cutoff) {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const auto& p : pts) {
      xmin = std::min(xmin, p.x); xmax = std::max(xmax, p.x);
      ymin = std::min(ymin, p.y); ymax = std::max(ymax, p.y);
    }
    if (pts.empty()) xmin = xmax = ymin = ymax = 0;
    x0 = xmin; y0 = ymin;
    cs = cutoff;
    // Keep the cell count proportional to the number of grains: a dilute or very elongated
    // scene gets larger cells rather than a grid that costs more than the grains.
    const double cap = 4.0 * static_cast<double>(pts.size()) + 1024.0;
    for (;;) {
      const double fx = std::floor((xmax - xmin) / cs) + 1, fy = std::floor((ymax - ymin) / cs) + 1;
      if (fx * fy <= cap) { nx = static_cast<int>(fx); ny = static_cast<int>(fy); break; }
      cs *= 1.5;
    }
    const std::size_t nc = static_cast<std::size_t>(nx) * ny;
    start.assign(nc + 1, 0);
    std::vector<std::uint32_t> cell(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      cell[k] = static_cast<std::uint32_t>(cell_y(pts[k].y) * nx + cell_x(pts[k].x));
      ++start[cell[k] + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    order.resize(pts.size());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < pts.size(); ++k) order[fill[cell[k]]++] = static_cast<std::uint32_t>(k);
  }
};
} // namespace

void World::wrap_grains() {
  if (!dom_.periodic()) return;
  auto wrap_one = [&](std::size_t i) -> int {
    int total = 0;
    for (int guard = 0; guard < 4; ++guard) {
      const int k = dom_.wrap_index(g_.x[i], g_.y[i]);
      if (!k) break;
      const Image& im = images_[k];
      im.apply(g_.x[i], g_.y[i]);
      im.rotate(g_.vx[i], g_.vy[i]);
      im.rotate(g_.ax[i], g_.ay[i]);
      im.rotate(g_.bx[i], g_.by[i]);
      total += (k == 1) ? 1 : -1; // sector: +Theta for image 1, -Theta for image 2
    }
    return total;
  };
  for (std::size_t i = 0; i < g_.n_free; ++i) wrap_one(i);
  if (dom_.kind == Domain::Kind::Sector)
    for (std::size_t i = g_.n_free; i < g_.size(); ++i) {
      const int turns = wrap_one(i);
      g_.wall_phi[i] += turns * dom_.theta; // the ring's frame follows its grain
    }
}

void World::sort_grains() {
  const std::size_t n = g_.size(), nf = g_.n_free;
  if (nf < 2) return;
  double xmin = 1e300, ymin = 1e300, xmax = -1e300;
  for (std::size_t i = 0; i < nf; ++i) {
    xmin = std::min(xmin, g_.x[i]); ymin = std::min(ymin, g_.y[i]); xmax = std::max(xmax, g_.x[i]);
  }
  const double cs = 2.0 * d_mean_;
  const auto nx = static_cast<std::uint64_t>((xmax - xmin) / cs) + 1;
  std::vector<std::uint64_t> key(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    const auto cx = static_cast<std::uint64_t>((g_.x[i] - xmin) / cs);
    const auto cy = static_cast<std::uint64_t>((g_.y[i] - ymin) / cs);
    // Serpentine rows keep consecutive cells adjacent at row ends too.
    key[i] = cy * nx + ((cy & 1) ? nx - 1 - cx : cx);
  }
  std::vector<std::uint32_t> new_to_old(n);
  std::iota(new_to_old.begin(), new_to_old.end(), 0u);
  std::stable_sort(new_to_old.begin(), new_to_old.begin() + nf,
                   [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  g_.permute(new_to_old);
  std::vector<std::uint32_t> old_to_new(n);
  for (std::size_t k = 0; k < n; ++k) old_to_new[new_to_old[k]] = static_cast<std::uint32_t>(k);
  for (auto& p : pairs_) {
    p.i = old_to_new[p.i];
    p.j = old_to_new[p.j];
    // Swapping the roles of i and j leaves ut, fn and ft unchanged (n and t both flip sign);
    // only the image of the partner becomes the inverse one.
    if (p.i > p.j) {
      std::swap(p.i, p.j);
      p.image = image_inverse_[p.image];
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
}

void World::rebuild() {
  wrap_grains();
  // Never at the first build: a freshly built world keeps the builder's numbering, which
  // callers may rely on; afterwards indices change, and Grains::id is the stable identity.
  if (cfg_.sort_every > 0 && rebuilds_ > 0 && rebuilds_ % static_cast<std::uint64_t>(cfg_.sort_every) == 0)
    sort_grains();

  const std::size_t n = g_.size(), nf = g_.n_free;
  double rmax = 0;
  for (std::size_t i = 0; i < n; ++i) rmax = std::max(rmax, g_.r[i]);
  const double skin = cfg_.skin * d_mean_;
  const double cutoff = 2 * rmax + skin;

  std::vector<Point> pts;
  pts.reserve(n + n / 4);
  for (std::size_t i = 0; i < n; ++i) pts.push_back({g_.x[i], g_.y[i], static_cast<std::uint32_t>(i), 0});
  if (dom_.periodic()) {
    // Ghost copies of the grains near an edge, placed where their images stand beyond the
    // opposite edge: the cell list then finds seam pairs like any other, in O(n).
    for (std::size_t i = 0; i < n; ++i) {
      const double px = g_.x[i], py = g_.y[i];
      if (dom_.kind == Domain::Kind::PeriodicBox) {
        const int sx = px < cutoff ? 1 : (px > dom_.Lx - cutoff ? -1 : 0);
        const int sy = py < cutoff ? 1 : (py > dom_.Ly - cutoff ? -1 : 0);
        for (int kx = -1; kx <= 1; ++kx)
          for (int ky = -1; ky <= 1; ++ky) {
            if ((!kx && !ky) || (kx && kx != sx) || (ky && ky != sy)) continue;
            const int idx = Domain::box_image_index(kx, ky);
            Point q{px, py, static_cast<std::uint32_t>(i), static_cast<std::uint8_t>(idx)};
            images_[idx].apply(q.x, q.y);
            pts.push_back(q);
          }
      } else {
        for (std::uint8_t k : {std::uint8_t{1}, std::uint8_t{2}}) {
          // Image 1 (rotation by +Theta) of a grain near the edge theta = 0 stands beyond
          // theta = Theta, and image 2 of one near theta = Theta stands below 0.
          const double edge = k == 1 ? 0.0 : dom_.theta;
          if (distance_to_ray(px, py, edge) >= cutoff) continue;
          Point q{px, py, static_cast<std::uint32_t>(i), k};
          images_[k].apply(q.x, q.y);
          pts.push_back(q);
        }
      }
    }
  }

  Grid grid;
  grid.build(pts, cutoff);

  // Old pairs are sorted by i: index them so each new pair finds its history in a few probes.
  std::vector<std::uint32_t> old_start(nf + 1, 0);
  for (const auto& p : pairs_) if (p.i < nf) ++old_start[p.i + 1];
  std::partial_sum(old_start.begin(), old_start.end(), old_start.begin());

  std::vector<Pair> fresh;
  fresh.reserve(pairs_.size() + n);
  const double kn = cfg_.material.kn();
  std::vector<std::uint32_t> found;
  for (std::uint32_t i = 0; i < nf; ++i) {
    const double xi = g_.x[i], yi = g_.y[i], ri = g_.r[i];
    const int cx = grid.cell_x(xi), cy = grid.cell_y(yi);
    found.clear();
    for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, grid.ny - 1); ++yy)
      for (int xx = std::max(cx - 1, 0); xx <= std::min(cx + 1, grid.nx - 1); ++xx) {
        const std::size_t c = static_cast<std::size_t>(yy) * grid.nx + xx;
        for (std::uint32_t q = grid.start[c]; q < grid.start[c + 1]; ++q) {
          const Point& pt = pts[grid.order[q]];
          if (pt.src <= i) continue; // each pair once, owned by its smaller (always free) index
          const double dx = pt.x - xi, dy = pt.y - yi, rc = ri + g_.r[pt.src] + skin;
          if (dx * dx + dy * dy < rc * rc) found.push_back(grid.order[q]);
        }
      }
    // Visit partners in index order: the pair list, hence the force sums, do not depend on
    // how the cells happened to be laid out.
    std::sort(found.begin(), found.end(), [&](std::uint32_t a, std::uint32_t b) {
      return pts[a].src != pts[b].src ? pts[a].src < pts[b].src : pts[a].image < pts[b].image;
    });
    for (std::uint32_t q : found) {
      const Point& pt = pts[q];
      Pair p{};
      p.i = i;
      p.j = pt.src;
      p.image = pt.image;
      const double mij = 1.0 / (g_.inv_m[i] + g_.inv_m[pt.src]);
      p.gn = 2.0 * zeta_ * std::sqrt(mij * kn);
      for (std::uint32_t o = old_start[i]; o < old_start[i + 1]; ++o)
        if (pairs_[o].j == pt.src) {
          const Pair& old = pairs_[o];
          p.touching = old.touching;
          p.sliding = old.sliding;
          p.ut = old.ut;
          p.fn = old.fn;
          p.ft = old.ft;
          break;
        }
      fresh.push_back(p);
    }
  }
  pairs_.swap(fresh);
  x_at_build_ = g_.x;
  y_at_build_ = g_.y;
  ++rebuilds_;
  need_rebuild_ = false;
}

} // namespace couette
