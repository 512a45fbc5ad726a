#pragma once
// A picture made of plots only (no grains): a grid of draw_plot panels under a title, drawn on
// an OSMesa context with the same fonts and plotting code as the frames, written as a PNG.
#include <filesystem>
#include <string>
#include <vector>

#include "render/plots.hpp"

namespace couette {

// Throws std::runtime_error (no OSMesa, cannot write) with a one-line reason.
void write_plot_grid_png(const std::filesystem::path& png, const std::vector<PlotSpec>& plots,
                         int columns, const std::string& title, int width, int height);

} // namespace couette
