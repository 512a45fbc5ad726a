#pragma once
// A whole picture for a movie frame or screenshot: the grains, their colour legend, a caption
// and, optionally, the profile plots panel beside them. Runs its own ImGui context on whatever
// GL context is current (OSMesa headless), so headless frames look like the GUI.
#include <memory>
#include <string>

#include "render/image_io.hpp"
#include "render/plots.hpp"
#include "render/renderer.hpp"

struct ImGuiContext;

namespace couette {

struct FrameOptions {
  DrawOptions draw;
  bool plots = true;            // the profiles panel on the right
  float plots_fraction = 0.42f; // of the frame width
  bool legend = true;
  bool caption = true;
  std::string title;            // e.g. the scene name, first in the caption
  bool inner_wall_zoom = false; // frame the first layers at the inner wall instead of the cell
  double layers = 8;
  ProfilePlotOptions profile;
};

// Where the caption band and the colour legend go over a grains view, shared by headless frames
// and the window so both look alike. ImGui coordinates (origin top left); the grains view is
// the rectangle [x0, x0 + width] x [0, height]. The caption is a white band at the top that the
// grains are not drawn under; the legend sits at the bottom, or at the top below the caption
// when the view has the wall at the bottom (the inner-wall view), so it never hides the wall.
struct OverlayLayout {
  float x0 = 0, width = 0, height = 0, font_size = 14;
  float caption_h = 0; // 0: no caption band
  ImVec2 legend_pos, legend_size;
  bool legend = true;
  // Height in pixels left to the grains below the caption band.
  float grains_height() const { return height - caption_h; }
};
OverlayLayout overlay_layout(float x0, float width, float height, float font_size, bool caption,
                             bool legend, bool wall_at_bottom);
void draw_overlay(ImDrawList*, const OverlayLayout&, const std::string& caption_text, const Legend&,
                  const PlotStyle&);

class FrameComposer {
public:
  // Needs a current GL 3.3 context with GL loaded. Font size scales with the frame height
  // (given here because the font atlas is built once).
  explicit FrameComposer(int frame_height = 720);
  ~FrameComposer();
  FrameComposer(const FrameComposer&) = delete;
  FrameComposer& operator=(const FrameComposer&) = delete;

  // Draws the frame into the current framebuffer, of the given size.
  void draw(const Snapshot&, const FrameOptions&, int width, int height);
  // A figure of plots only (campaign reports): a title line and the panels in a grid.
  void draw_plots(const std::vector<PlotSpec>& panels, const std::string& title, int columns,
                  int width, int height);
  bool unicode() const { return style_.unicode; }
  Renderer& renderer() { return *renderer_; }

private:
  std::unique_ptr<Renderer> renderer_;
  ImGuiContext* imgui_ = nullptr;
  PlotStyle style_;
};

} // namespace couette
