#include "render/layer_map_image.hpp"

#include <algorithm>
#include <cmath>

namespace couette {

float layer_map_scale(const SnapshotLayerMap& m) {
  // Over the flowing grains only: the wall grains stand still in this frame, each a bin holding
  // its centre at every sample, far above any layer.
  std::vector<float> v;
  const int first =
      m.n_r > 0
          ? std::clamp(int(std::ceil((m.flowing_from - m.r_min) / (m.r_max - m.r_min) * m.n_r)), 0,
                       m.n_r)
          : 0;
  for (std::size_t k = std::size_t(first) * std::size_t(m.n_s); k < m.density.size(); ++k)
    if (m.density[k] > 0) v.push_back(m.density[k]);
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, std::size_t(0.995 * double(v.size())));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

RgbImage layer_map_image(const SnapshotLayerMap& m, int px_per_d) {
  if (m.n_s <= 0 || m.n_r <= 0 || m.density.size() != std::size_t(m.n_s) * m.n_r)
    return RgbImage(1, 1);
  const int W = std::max(1, int(std::lround(m.s_max * px_per_d)));
  const int H = std::max(1, int(std::lround((m.r_max - m.r_min) * px_per_d)));
  RgbImage img(W, H);
  const float top = layer_map_scale(m);
  for (int y = 0; y < H; ++y) {
    const double rr = m.r_max - (y + 0.5) / px_per_d; // r - Ri at this row (top row first)
    const int ir = std::clamp(int((rr - m.r_min) / (m.r_max - m.r_min) * m.n_r), 0, m.n_r - 1);
    for (int x = 0; x < W; ++x) {
      const int is = std::clamp(int((x + 0.5) / W * m.n_s), 0, m.n_s - 1);
      const float d = m.density[std::size_t(ir) * m.n_s + is];
      const Rgb c = sample(ColorMap::Magma, top > 0 ? d / top : 0.0f);
      std::uint8_t* p = img.pixel(x, y);
      p[0] = std::uint8_t(std::lround(c.r * 255));
      p[1] = std::uint8_t(std::lround(c.g * 255));
      p[2] = std::uint8_t(std::lround(c.b * 255));
    }
  }
  // Ticks at each whole d of r - Ri, a quarter of a diameter long.
  for (int k = int(std::ceil(m.r_min)); k <= int(std::floor(m.r_max)); ++k) {
    const int y = int(std::lround((m.r_max - k) * px_per_d));
    if (y < 0 || y >= H) continue;
    for (int x = 0; x < std::min(W, px_per_d / 4); ++x)
      std::fill_n(img.pixel(x, y), 3, std::uint8_t(255));
  }
  return img;
}

} // namespace couette
