#include "sim/structure.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace couette {

int layer_index(double r_minus_Ri) {
  return std::max(1, 1 + static_cast<int>(std::floor(r_minus_Ri - kInnerWallSurface)));
}

void fill_structure(Snapshot& s) {
  const std::size_t n = s.x.size();
  std::vector<std::complex<double>> sum(n, 0.0);
  std::vector<int> count(n, 0);
  for (const SnapshotContact& c : s.contacts) {
    if (c.i >= n || c.j >= n) continue;
    // The bond seen from j points the other way: phi + pi, and 6 pi is a full turn, so both
    // grains get the same phase.
    const double phi = std::atan2(double(c.y1) - c.y0, double(c.x1) - c.x0);
    const std::complex<double> z = std::polar(1.0, 6 * phi);
    for (std::uint32_t k : {c.i, c.j}) {
      sum[k] += z;
      ++count[k];
    }
  }
  s.order.assign(n, -1.0f);
  for (std::size_t i = 0; i < n; ++i)
    if (count[i] >= 2) s.order[i] = float(std::abs(sum[i]) / count[i]);
  s.layer.assign(n, 0);
  if (!s.annular) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != GrainKind::Free) continue;
    const double rr = std::hypot(double(s.x[i]), double(s.y[i])) - s.Ri;
    s.layer[i] = static_cast<std::uint8_t>(std::min(255, layer_index(rr)));
  }
}

} // namespace couette
