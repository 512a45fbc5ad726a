#pragma once
// Pixel checks for the offscreen render tests: which pixel a world point lands on, and a colour
// compared channel by channel at the tolerance the rasteriser allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "render/colormap.hpp"
#include "render/image_io.hpp"
#include "render/renderer.hpp"

namespace couette::pixels {

inline std::uint8_t byte(float c) { return std::uint8_t(std::lround(c * 255)); }

// Tolerance on 8-bit channels: the centre of a grain is covered fully (alpha 1), so only the
// rounding of the interpolated attribute and of the blend can move it, by at most one step;
// 2 leaves room for a rasteriser that rounds differently (llvmpipe is exact here).
constexpr int tol = 2;

inline void expect_rgb(const std::uint8_t* p, Rgb c, const std::string& what) {
  EXPECT_NEAR(p[0], byte(c.r), tol) << what;
  EXPECT_NEAR(p[1], byte(c.g), tol) << what;
  EXPECT_NEAR(p[2], byte(c.b), tol) << what;
}

// An unrotated w x h view centred on the origin at `ppu` pixels per unit.
inline View centred_view(int w, int h, double ppu) {
  View v;
  v.pixels_per_unit = ppu;
  v.width = w;
  v.height = h;
  return v;
}

// Pixel of the image (top row first) that world point (x, y) falls on under an unrotated view.
inline const std::uint8_t* at(const RgbImage& img, const View& v, double x, double y) {
  return img.pixel(int(std::floor(0.5 * v.width + (x - v.cx) * v.pixels_per_unit)),
                   int(std::floor(0.5 * v.height - (y - v.cy) * v.pixels_per_unit)));
}

} // namespace couette::pixels
