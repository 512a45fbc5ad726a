#include "sim/layer_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "sim/structure.hpp"

namespace couette {

namespace {

// Angle of (x, y) in the frame co-rotating with the inner wall, in [0, Theta).
double co_rotating_angle(double x, double y, double wall_angle, double Theta) {
  double a = std::fmod(std::atan2(y, x) - wall_angle, Theta);
  if (a < 0) a += Theta;
  return a;
}

} // namespace

LayerMap::LayerMap(const World& w, LayerMapOptions opt) : opt_(opt) {
  if (!w.walls().present) throw std::invalid_argument("LayerMap: the world has no annular cell");
  Ri_ = w.walls().Ri;
  Theta_ = w.domain().sector_angle();
  s_max_ = Ri_ * Theta_;
  n_s_ = std::max(1, int(std::ceil(s_max_ / opt_.ds)));
  n_r_ = std::max(1, int(std::ceil((opt_.depth + opt_.below) / opt_.dr)));
  count_.assign(std::size_t(n_s_) * n_r_, 0);
}

void LayerMap::sample(const World& w) {
  const Grains& g = w.grains();
  const double a0 = w.walls().inner_angle;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double rr = std::hypot(g.x[i], g.y[i]) - Ri_;
    const int ir = int(std::floor((rr + opt_.below) / opt_.dr));
    if (ir < 0 || ir >= n_r_) continue;
    const int is = std::min(
        n_s_ - 1, int(co_rotating_angle(g.x[i], g.y[i], a0, Theta_) * Ri_ / (s_max_ / n_s_)));
    ++count_[std::size_t(ir) * n_s_ + is];
  }
  ++samples_;
}

void LayerMap::clear() {
  std::fill(count_.begin(), count_.end(), 0u);
  samples_ = 0;
}

SnapshotLayerMap LayerMap::snapshot() const {
  SnapshotLayerMap m;
  m.n_s = n_s_;
  m.n_r = n_r_;
  m.s_max = s_max_;
  m.r_min = -opt_.below;
  m.r_max = -opt_.below + n_r_ * opt_.dr;
  m.samples = samples_;
  m.flowing_from = kInnerWallSurface;
  m.density.assign(count_.size(), 0.0f);
  if (samples_ == 0) return m;
  // A bin is an annular piece: arc ds at Ri is the angle ds / Ri, so its area at radius r is
  // (ds / Ri) r dr.
  const double ds = s_max_ / n_s_;
  for (int ir = 0; ir < n_r_; ++ir) {
    const double r = Ri_ + m.r_min + (ir + 0.5) * opt_.dr;
    const double area = ds / Ri_ * r * opt_.dr;
    for (int is = 0; is < n_s_; ++is) {
      const std::size_t k = std::size_t(ir) * n_s_ + is;
      m.density[k] = float(count_[k] / (area * double(samples_)));
    }
  }
  return m;
}

std::string LayerMap::to_csv() const {
  const SnapshotLayerMap m = snapshot();
  std::ostringstream os;
  os << "s,r_minus_Ri,density\n";
  const double ds = m.s_max / m.n_s, dr = (m.r_max - m.r_min) / m.n_r;
  char b[96];
  for (int ir = 0; ir < m.n_r; ++ir)
    for (int is = 0; is < m.n_s; ++is) {
      std::snprintf(b, sizeof b, "%.4f,%.4f,%.6g\n", (is + 0.5) * ds, m.r_min + (ir + 0.5) * dr,
                    double(m.density[std::size_t(ir) * m.n_s + is]));
      os << b;
    }
  return os.str();
}

// ---------------------------------------------------------------------------------------------

void WallSlip::sample(const World& w) {
  const Grains& g = w.grains();
  const double Ri = w.walls().Ri;
  double v = 0, sp = 0;
  int n = 0;
  for (std::size_t i = 0; i < g.n_free; ++i) {
    const double r = std::hypot(g.x[i], g.y[i]);
    if (layer_index(r - Ri) != 1) continue;
    v += (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) / r;
    sp += g.w[i];
    ++n;
  }
  Omega_ = w.walls().Omega;
  V_ = Omega_ * Ri;
  if (n == 0) return;
  v_sum_ += v / n;
  spin_sum_ += sp / n;
  ++n_;
}

double WallSlip::v_ratio() const { return n_ && V_ != 0 ? v_sum_ / double(n_) / V_ : 0.0; }
double WallSlip::spin() const { return n_ ? spin_sum_ / double(n_) : 0.0; }

void WallSlip::fill(Snapshot& s) const {
  s.slip_samples = n_;
  s.slip_v = v_ratio();
  s.slip_spin = spin();
  s.wall_spin = Omega_;
}

// ---------------------------------------------------------------------------------------------

void Trails::after_step(const World& w) {
  const Walls& wl = w.walls();
  const double travel = wl.inner_angle * wl.Ri;
  if (std::fabs(travel - last_) < every_) return;
  last_ = travel;
  const Grains& g = w.grains();
  const double Theta = w.domain().sector_angle();
  Sample smp{travel, {}};
  for (std::size_t i = 0; i < g.n_free; ++i) {
    const double r = std::hypot(g.x[i], g.y[i]);
    const int layer = layer_index(r - wl.Ri);
    if (layer > layers_) continue;
    const double a = co_rotating_angle(g.x[i], g.y[i], wl.inner_angle, Theta);
    smp.points.push_back({g.id[i], std::uint8_t(layer), float(a * wl.Ri), float(r)});
  }
  samples_.push_back(std::move(smp));
  while (!samples_.empty() && std::fabs(travel - samples_.front().travel) > travel_)
    samples_.pop_front();
}

void Trails::fill(Snapshot& s, const World& w) const {
  s.trails.clear();
  if (samples_.empty()) return;
  const Walls& wl = w.walls();
  const double Theta = w.domain().sector_angle();
  // One trail per grain of the latest sample, walked back through the older ones; a jump of
  // more than half the sector is the periodic seam: the trail stops there.
  std::vector<std::uint32_t> ids;
  for (const Point& p : samples_.back().points) ids.push_back(p.id);
  std::vector<std::size_t> order(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  std::vector<std::vector<std::pair<float, float>>> pts(ids.size());
  std::vector<bool> cut(ids.size(), false);
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it) {
    for (const Point& p : it->points) {
      auto f = std::lower_bound(order.begin(), order.end(), p.id,
                                [&](std::size_t k, std::uint32_t id) { return ids[k] < id; });
      if (f == order.end() || ids[*f] != p.id || cut[*f]) continue;
      auto& v = pts[*f];
      if (!v.empty() && std::fabs(v.back().first - p.s) > 0.5 * Theta * wl.Ri) {
        cut[*f] = true;
        continue;
      }
      v.push_back({p.s, p.r});
    }
  }
  // The co-rotating angle is known modulo the sector: adding the wall's angle (which grows
  // without bound) gives the grain's angle up to whole sectors. Each trail is turned by the
  // whole sectors that put its newest point on the grain as the world holds it now, so it is
  // drawn where the grain is drawn, whatever the wall's angle.
  const Grains& g = w.grains();
  std::vector<std::int64_t> index_of;
  for (std::size_t i = 0; i < g.n_free; ++i) {
    if (g.id[i] >= index_of.size()) index_of.resize(std::size_t(g.id[i]) + 1, -1);
    index_of[g.id[i]] = std::int64_t(i);
  }
  const auto& last = samples_.back().points;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (pts[k].size() < 2) continue;
    SnapshotTrail t;
    t.id = ids[k];
    t.layer = last[k].layer;
    const double newest = pts[k].front().first / wl.Ri + wl.inner_angle;
    double now = Theta * 0.5; // a grain gone from the world: its trail in the primary sector
    if (t.id < index_of.size() && index_of[t.id] >= 0) {
      const std::size_t i = std::size_t(index_of[t.id]);
      now = std::atan2(g.y[i], g.x[i]);
    }
    const double turn = Theta * std::round((now - newest) / Theta);
    for (auto it = pts[k].rbegin(); it != pts[k].rend(); ++it) { // oldest first
      const double a = it->first / wl.Ri + wl.inner_angle + turn;
      t.x.push_back(float(it->second * std::cos(a)));
      t.y.push_back(float(it->second * std::sin(a)));
    }
    s.trails.push_back(std::move(t));
  }
}

} // namespace couette
