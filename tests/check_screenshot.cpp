// Checks that a screenshot of the window shows the real cell, not only that it has the right
// size: wall grains (black, as in the paper's Fig. 1), coloured flowing grains between the
// controls and the plots, and the profile plots with data in the right-hand panel.
//   couette_check_screenshot FILE WIDTH HEIGHT
// The layout it assumes is gui.cpp's: controls on the left (min(340, 0.3 W) wide), plots on the
// right (0.36 W), grains between. Exit 0 when all is there, 1 with a line naming what is missing.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "render/image_io.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s FILE WIDTH HEIGHT\n", argv[0]);
    return 2;
  }
  try {
    const couette::RgbImage img = couette::read_png(argv[1]);
    const int W = std::atoi(argv[2]), H = std::atoi(argv[3]);
    if (img.width != W || img.height != H) {
      std::fprintf(stderr, "%s: %dx%d, expected %dx%d\n", argv[1], img.width, img.height, W, H);
      return 1;
    }
    const int gx0 = std::min(340, int(0.3 * W)), gx1 = W - int(0.36 * W);
    long black = 0, coloured = 0, plot_line = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::uint8_t* p = img.pixel(x, y);
        const int r = p[0], g = p[1], b = p[2];
        const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
        if (x >= gx0 && x < gx1) {
          if (hi < 40) ++black;              // wall grains (and text, a little)
          else if (hi - lo > 60) ++coloured; // a colour map, not the grey background
        } else if (x >= gx1) {
          // The data colour of the plots (render/plots.cpp c_data = 31,100,180).
          if (std::abs(r - 31) < 40 && std::abs(g - 100) < 40 && std::abs(b - 180) < 40)
            ++plot_line;
        }
      }
    std::printf(
        "%s: %ld black, %ld coloured pixels among the grains; %ld plot-data pixels in the panel\n",
        argv[1], black, coloured, plot_line);
    // Thresholds: R25 at 1600x900 has ~118 wall grains of ~8 px across (~5000 black pixels) and
    // ~1500 flowing grains (~60000 coloured); the six plots' data lines are ~3000 pixels.
    // A tenth of each leaves room for other layouts and still fails on an empty window.
    if (black < 500) {
      std::fprintf(stderr, "no black wall grains in the grain area\n");
      return 1;
    }
    if (coloured < 6000) {
      std::fprintf(stderr, "too few coloured grain pixels in the grain area\n");
      return 1;
    }
    if (plot_line < 300) {
      std::fprintf(stderr, "no plotted profile data in the panel\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
