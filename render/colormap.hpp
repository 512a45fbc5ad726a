#pragma once
// Colour maps as a few anchor colours (sRGB) with linear interpolation between them. Eleven
// anchors are enough: the maps below are smooth, and the interpolation error is below what a
// byte per channel resolves on the screen.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace couette {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

inline Rgb mix(Rgb a, Rgb b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// Viridis and magma: perceptually uniform, readable in grey and by colour-blind viewers.
// Coolwarm (Moreland): diverging with a neutral middle, for signed quantities (spin).
enum class ColorMap { Viridis, Magma, CoolWarm };

namespace detail {
constexpr Rgb hex(std::uint32_t v) {
  return {((v >> 16) & 0xff) / 255.0f, ((v >> 8) & 0xff) / 255.0f, (v & 0xff) / 255.0f};
}
inline constexpr std::array<Rgb, 11> viridis = {
    hex(0x440154), hex(0x482475), hex(0x414487), hex(0x355f8d), hex(0x2a788e), hex(0x21918c),
    hex(0x22a884), hex(0x44bf70), hex(0x7ad151), hex(0xbddf26), hex(0xfde725)};
inline constexpr std::array<Rgb, 11> magma = {
    hex(0x000004), hex(0x140e36), hex(0x3b0f70), hex(0x641a80), hex(0x8c2981), hex(0xb73779),
    hex(0xde4968), hex(0xf7705c), hex(0xfe9f6d), hex(0xfecf92), hex(0xfcfdbf)};
inline constexpr std::array<Rgb, 9> coolwarm = {hex(0x3b4cc0), hex(0x6282ea), hex(0x8db0fe),
                                                hex(0xb8d0f9), hex(0xdddddd), hex(0xf5c4ad),
                                                hex(0xf49a7b), hex(0xde604d), hex(0xb40426)};

template <std::size_t N> Rgb sample(const std::array<Rgb, N>& a, float t) {
  if (!(t > 0.0f)) return a.front(); // also catches NaN: a bad value shows as the low end
  if (t >= 1.0f) return a.back();
  const float s = t * float(N - 1);
  const std::size_t k = std::min<std::size_t>(std::size_t(s), N - 2);
  return mix(a[k], a[k + 1], s - float(k));
}
} // namespace detail

// t in [0, 1]; values outside are clamped.
inline Rgb sample(ColorMap m, float t) {
  switch (m) {
    case ColorMap::Viridis: return detail::sample(detail::viridis, t);
    case ColorMap::Magma: return detail::sample(detail::magma, t);
    case ColorMap::CoolWarm: return detail::sample(detail::coolwarm, t);
  }
  return {};
}

inline std::uint32_t pack_rgba(Rgb c, float a = 1.0f) {
  auto q = [](float v) { return std::uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return q(c.r) | (q(c.g) << 8) | (q(c.b) << 16) | (q(a) << 24);
}

} // namespace couette
