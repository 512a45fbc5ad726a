#pragma once
// Radial-profile plots, colour legends and captions drawn with ImGui draw lists. They need a
// current ImGui context but no window: the GUI draws them inside ImGui windows, headless frames
// draw them onto the background list of an ImGui context running on the OSMesa context.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <imgui.h>

#include "render/renderer.hpp"
#include "sim/snapshot.hpp"

namespace couette {

struct PlotStyle {
  ImFont* font = nullptr; // nullptr: the context's default font
  float font_size = 14;
  bool unicode = false; // the font has Greek letters and sub/superscripts
  ImU32 text = IM_COL32(30, 30, 34, 255);
  ImU32 axis = IM_COL32(70, 70, 76, 255);
  ImU32 grid = IM_COL32(0, 0, 0, 26);
  ImU32 panel = IM_COL32(255, 255, 255, 255);
};

// Loads DejaVu Sans (Debian's fonts-dejavu-core) at `pixels` with Greek and sub/superscripts
// into the current context's atlas and returns it with style.unicode set; falls back to
// ImGui's built-in ASCII font when the file is not there.
PlotStyle load_plot_font(float pixels);

struct Series {
  std::vector<double> x, y;
  ImU32 colour = IM_COL32(0, 0, 0, 255);
  float thickness = 2;
  bool dashed = false;
  bool markers = false; // points instead of a line (mu* against I is a cloud, not a curve)
  std::string label;    // shown in the plot's key when not empty
};

// Vertical error bars y +/- err at the points (x, y).
struct ErrorBars {
  std::vector<double> x, y, err;
  ImU32 colour = IM_COL32(0, 0, 0, 255);
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  // Axis limits; NaN: from the data (with a little margin).
  double xmin = std::numeric_limits<double>::quiet_NaN(), xmax = xmin, ymin = xmin, ymax = xmin;
  std::vector<Series> series;
  std::vector<ErrorBars> error_bars;
  std::string empty_note = "no data yet";
  // Optional shaded band from the bottom of the plot up to band_top (e.g. a noise level below
  // which differences are not resolved); NaN: none.
  double band_top = std::numeric_limits<double>::quiet_NaN();
  ImU32 band_colour = IM_COL32(120, 160, 220, 60);
};

// One plot with axes, ticks, labels and a key, in the rectangle [p0, p0 + size].
void draw_plot(ImDrawList*, ImVec2 p0, ImVec2 size, const PlotSpec&, const PlotStyle&);

struct ProfilePlotOptions {
  bool nu_first_layers = false; // nu on the fine bins over the first layers only
  // The steady profiles from before the last change of V, P or mu, drawn grey under the live
  // ones and labelled (null: none), so a change shows against what it changed from.
  const Snapshot* ghost = nullptr;
  std::string ghost_label;
  double first_layers = 6; // how many diameters "the first layers" are
  // Which of profile_plots' panels to draw, bit k for panel k (the classroom preset shows three).
  unsigned panels = ~0u;
};

// Where draw_profile_panels put each plot (for tooltips over them).
struct PlotRect {
  ImVec2 p0, size;
  int index; // into profile_plots() (draw_profile_panels) or the list drawn (draw_plot_grid)
};

// The live radial profiles with the SPEC's reference relations beside them:
// v_theta/V_theta (log), nu (smooth and fine), sigma_rr and sigma_rt with S (Ri/r)^2,
// mu* against I with mu*_min + b I, Z, and M. Six panels in a grid filling the rectangle.
std::vector<PlotSpec> profile_plots(const Snapshot&, const ProfilePlotOptions&, bool unicode);
std::vector<PlotRect> draw_profile_panels(ImDrawList*, ImVec2 p0, ImVec2 size, const Snapshot&,
                                          const ProfilePlotOptions&, const PlotStyle&,
                                          int columns = 2);
// What each of profile_plots' panels shows, how it is measured and its reference relation
// (the SPEC section it comes from), for a "?" tooltip.
const char* profile_plot_help(int index);

// Plots in a grid of `columns` filling the rectangle, row by row; each one's place, indexed by
// its position in the list.
std::vector<PlotRect> draw_plot_grid(ImDrawList*, ImVec2 p0, ImVec2 size,
                                     const std::vector<PlotSpec>&, const PlotStyle&, int columns);

// A horizontal colour bar with ticks and its title, in [p0, p0 + size].
void draw_legend(ImDrawList*, ImVec2 p0, ImVec2 size, const Legend&, const PlotStyle&);

// A one-line summary of the state (time, wall travel, V_theta, S, R_o, ..., steady or settling).
std::string caption(const Snapshot&, bool unicode);
// The slip at the wall in one line (empty before the first sample).
std::string slip_label(const Snapshot&, bool unicode);

} // namespace couette
