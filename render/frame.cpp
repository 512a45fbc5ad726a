#include "render/frame.hpp"

#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/gl_loader.hpp"

namespace couette {

namespace {

// Starts a frame of the composer's own ImGui context (not the window's, which may be current)
// at the framebuffer's size; returns the context to give back to end_imgui_frame.
ImGuiContext* begin_imgui_frame(ImGuiContext* ours, int width, int height) {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(ours);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(width), float(height));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = 1.0f / 30.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  return previous;
}

void end_imgui_frame(ImGuiContext* previous) {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  ImGui::SetCurrentContext(previous);
}

} // namespace

FrameComposer::FrameComposer(int frame_height) : renderer_(std::make_unique<Renderer>()) {
  // Remember whoever's context was current (the GUI's): this one must not replace it.
  ImGuiContext* previous = ImGui::GetCurrentContext();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr; // a headless frame has no layout to remember
  io.LogFilename = nullptr;
  style_ = load_plot_font(std::clamp(frame_height / 45.0f, 12.0f, 40.0f));
  const bool ok = ImGui_ImplOpenGL3_Init(kGlslVersion);
  ImGui::SetCurrentContext(previous);
  if (!ok) {
    ImGui::DestroyContext(imgui_);
    throw std::runtime_error("the ImGui OpenGL3 backend does not start on this context");
  }
}

FrameComposer::~FrameComposer() {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(imgui_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(imgui_);
  ImGui::SetCurrentContext(previous == imgui_ ? nullptr : previous);
}

OverlayLayout overlay_layout(float x0, float width, float height, float fs, bool caption,
                             bool legend, bool wall_at_bottom) {
  OverlayLayout L;
  L.x0 = x0, L.width = width, L.height = height, L.font_size = fs, L.legend = legend;
  L.caption_h = caption ? std::ceil(1.6f * fs) : 0.0f;
  const float lw = std::min(width - 1.2f * fs, 26.0f * fs), lh = 4.3f * fs;
  const float ly = wall_at_bottom ? L.caption_h + 0.6f * fs : height - lh - 0.6f * fs;
  L.legend_pos = ImVec2(x0 + 0.6f * fs, ly);
  L.legend_size = ImVec2(lw, lh);
  return L;
}

void draw_overlay(ImDrawList* dl, const OverlayLayout& L, const std::string& cap,
                  const Legend& legend, const PlotStyle& style) {
  const float fs = L.font_size;
  if (L.caption_h > 0) {
    dl->AddRectFilled(ImVec2(L.x0, 0), ImVec2(L.x0 + L.width, L.caption_h),
                      IM_COL32(255, 255, 255, 255));
    dl->AddText(style.font, fs, ImVec2(L.x0 + 0.6f * fs, 0.3f * fs), style.text, cap.c_str());
  }
  if (L.legend) draw_legend(dl, L.legend_pos, L.legend_size, legend, style);
}

void FrameComposer::draw(const Snapshot& s, const FrameOptions& o, int width, int height) {
  const int plots_w =
      o.plots ? int(std::lround(width * std::clamp(o.plots_fraction, 0.1f, 0.8f))) : 0;
  const int grains_w = width - plots_w;
  const float fs = style_.font_size;
  const OverlayLayout L =
      overlay_layout(0, float(grains_w), float(height), fs, o.caption, o.legend, o.inner_wall_zoom);
  // Grains on the left below the caption, GL coordinates (origin lower left).
  const int gh = std::max(1, int(L.grains_height()));
  const View view = o.inner_wall_zoom ? inner_wall_view(s, 0, 0, grains_w, gh, o.layers)
                                      : fit_view(s, 0, 0, grains_w, gh, o.draw.replicate);
  glViewport(0, 0, width, height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.90f, 0.90f, 0.89f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  renderer_->draw(s, view, o.draw);

  ImGuiContext* previous = begin_imgui_frame(imgui_, width, height);
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  std::string cap = caption(s, style_.unicode);
  if (!o.title.empty()) cap = o.title + "   " + cap;
  draw_overlay(dl, L, cap, renderer_->legend(), style_);
  if (o.plots) {
    const float x0 = float(grains_w);
    dl->AddRectFilled(ImVec2(x0, 0), ImVec2(float(width), float(height)),
                      IM_COL32(232, 232, 228, 255));
    const float m = 0.5f * fs;
    draw_profile_panels(dl, ImVec2(x0 + m, m),
                        ImVec2(float(plots_w) - 2 * m, float(height) - 2 * m), s, o.profile, style_,
                        plots_w > 900 ? 3 : 2);
  }
  end_imgui_frame(previous);
}

void FrameComposer::draw_plots(const std::vector<PlotSpec>& panels, const std::string& title,
                               int columns, int width, int height) {
  glViewport(0, 0, width, height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.91f, 0.91f, 0.89f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGuiContext* previous = begin_imgui_frame(imgui_, width, height);
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float fs = style_.font_size, m = 0.6f * fs;
  const float title_h = title.empty() ? 0 : 1.6f * fs;
  if (!title.empty())
    dl->AddText(style_.font, fs * 1.05f, ImVec2(m, 0.35f * fs), style_.text, title.c_str());
  draw_plot_grid(dl, ImVec2(m, title_h + m),
                 ImVec2(float(width) - 2 * m, float(height) - title_h - 2 * m), panels, style_,
                 columns);
  end_imgui_frame(previous);
}

} // namespace couette
