// Pixel tests of the wall-structure views on hand-made snapshots: the local-order colouring on
// crystals of known |psi_6|, the layer colouring on grains in known layers, and the layer-map
// picture of a map with one known hot band.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "render/layer_map_image.hpp"
#include "render/offscreen.hpp"
#include "render/renderer.hpp"
#include "sim/structure.hpp"
#include "tests/pixel_checks.hpp"
#include "tests/snapshot_fixtures.hpp"

using namespace couette;
using couette::pixels::at;
using couette::pixels::expect_rgb;

namespace {

// Two crystals side by side: a hexagonal star centred at (-3, 0), a square one at (3, 0).
Snapshot two_crystals() {
  Snapshot s;
  fixtures::add_star(s, -3, 0, 6, 0.2);
  fixtures::add_star(s, 3, 0, 4, 0.2);
  s.xmin = -5;
  s.xmax = 5;
  s.ymin = -2;
  s.ymax = 2;
  fill_structure(s);
  return s;
}

} // namespace

TEST(StructureColouring, OrderShowsTheHexagonalCrystalAtOneAndTheSquareAtZero) {
  const int W = 200, H = 80;
  OffscreenContext ctx(W, H);
  Renderer r;
  const Snapshot s = two_crystals();
  const View v = pixels::centred_view(W, H, 20);
  DrawOptions o;
  o.colouring = Colouring::LocalOrder;
  r.draw(s, v, o);
  const RgbImage img = ctx.read();
  expect_rgb(at(img, v, -3, 0), sample(ColorMap::Viridis, 1.0f), "hexagonal centre: |psi_6| = 1");
  expect_rgb(at(img, v, 3, 0), sample(ColorMap::Viridis, 0.0f), "square centre: |psi_6| = 0");
  // An outer grain has one contact: no defined order, the plain grain colour (not viridis 0).
  const auto colours = Renderer::grain_colours(s, o, nullptr);
  EXPECT_EQ(colours[1], Renderer::grain_colours(
                            s, DrawOptions{.colouring = Colouring::Mobilisation}, nullptr)[1]);
  EXPECT_NE(r.legend().title.find("psi_6"), std::string::npos);
}

TEST(StructureColouring, LayerColouringPaintsKnownLayers) {
  const int W = 120, H = 240;
  OffscreenContext ctx(W, H);
  Renderer r;
  Snapshot s;
  s.annular = true;
  s.Ri = 25;
  s.Ro = 50;
  s.sector = 0.25;
  // Along the 45 degree line: a wall grain at Ri, free grains at r - Ri = 1, 2, 3, 10.
  const double a = std::numbers::pi / 4;
  for (double rr : {0.0, 1.0, 2.0, 3.0, 10.0})
    fixtures::add_grain(s, (25 + rr) * std::cos(a), (25 + rr) * std::sin(a), 0.45,
                        rr == 0 ? GrainKind::InnerWall : GrainKind::Free);
  fill_structure(s);
  View v = pixels::centred_view(W, H, 12);
  v.cx = 30 * std::cos(a);
  v.cy = 30 * std::sin(a);
  DrawOptions o;
  o.colouring = Colouring::Layer;
  r.draw(s, v, o);
  const RgbImage img = ctx.read();
  auto centre = [&](double rr) {
    return at(img, v, (25 + rr) * std::cos(a), (25 + rr) * std::sin(a));
  };
  expect_rgb(centre(0), Rgb{0, 0, 0}, "wall grain");
  for (int k = 1; k <= 3; ++k) expect_rgb(centre(k), layer_colour(k), "layer " + std::to_string(k));
  expect_rgb(centre(10), Rgb{0.86f, 0.86f, 0.84f}, "layer 11: beyond the coloured ones, plain");
  EXPECT_EQ(r.legend().lo, 1);
  EXPECT_EQ(r.legend().hi, float(kLayerColours));
}

TEST(LayerMapImage, AHotBandShowsAtItsHeightWithTicksAtWholeDiameters) {
  SnapshotLayerMap m;
  m.n_s = 20;
  m.n_r = 90;
  m.s_max = 2;  // 2 d of arc
  m.r_min = -1; // r - Ri from -1 to 8
  m.r_max = 8;
  m.samples = 1;
  m.density.assign(std::size_t(m.n_s) * m.n_r, 0.1f);
  // A dense band at r - Ri in [1.0, 1.1): rows 20 of 0.1 d each from r_min.
  for (int is = 0; is < m.n_s; ++is) m.density[std::size_t(20) * m.n_s + is] = 5.0f;
  const int ppd = 40;
  const RgbImage img = layer_map_image(m, ppd);
  ASSERT_EQ(img.width, 2 * ppd);
  ASSERT_EQ(img.height, 9 * ppd);
  // The band is 1/90 of the bins, more than the 0.5 % above the 99.5th percentile: the scale's
  // top is the band's density.
  const float top = layer_map_scale(m);
  EXPECT_EQ(top, 5.0f);
  auto row = [&](double rr) { return int(std::floor((m.r_max - rr) * ppd)); };
  const Rgb band = sample(ColorMap::Magma, 5.0f / top), rest = sample(ColorMap::Magma, 0.1f / top);
  expect_rgb(img.pixel(img.width / 2, row(1.05)), band, "the band at r - Ri = 1.05");
  expect_rgb(img.pixel(img.width / 2, row(3.05)), rest, "elsewhere");
  expect_rgb(img.pixel(2, row(2.0)), Rgb{1, 1, 1}, "tick at r - Ri = 2");
  expect_rgb(img.pixel(ppd / 2, row(2.0)), rest, "the tick is a quarter of a diameter long");
  EXPECT_EQ(layer_map_image(SnapshotLayerMap{}).width, 1);
}
