#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui_panels.hpp"
#include "render/frame.hpp"

namespace couette {

// The grains' part of the framebuffer below the caption band; GL's origin is at the lower
// left, so the viewport starts at y = 0 and stops under the band.
static View frame_view(GuiState& st, const GuiLayout& L, const OverlayLayout& O) {
  const int vx = int(std::lround(L.gx0 * L.px_scale)), vw = std::max(1, int(std::lround((L.gx1 - L.gx0) * L.px_scale)));
  const int vh = std::max(1, int(std::lround(O.grains_height() * L.px_scale)));
  Ui& ui = st.ui;
  if (ui.framing == Framing::Fit) ui.view = fit_view(st.snap, vx, 0, vw, vh, ui.draw.replicate);
  else if (ui.framing == Framing::InnerWall) ui.view = inner_wall_view(st.snap, vx, 0, vw, vh);
  ui.view.x = vx;
  ui.view.y = 0;
  ui.view.width = vw;
  ui.view.height = vh;
  return ui.view;
}

static void mouse(GuiState& st, const GuiLayout& L, const OverlayLayout& O) {
  const ImGuiIO& io = ImGui::GetIO();
  Ui& ui = st.ui;
  const ImVec2 m = io.MousePos;
  const bool in_grains = m.x >= L.gx0 && m.x < L.gx1 && m.y >= O.caption_h && m.y < L.H && !io.WantCaptureMouse;
  if (in_grains && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) ui.dragging = true, ui.last_x = m.x, ui.last_y = m.y;
  // A click that did not drag picks the grain under it (app/panel_inspector.cpp).
  if (in_grains && ImGui::IsMouseReleased(ImGuiMouseButton_Left) && io.MouseDragMaxDistanceSqr[0] < 16) {
    ui.view.world_at((m.x - L.gx0) * L.px_scale, (m.y - O.caption_h) * L.px_scale, ui.pick_x, ui.pick_y);
    ui.pick = true;
  }
  if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) ui.dragging = false;
  if (ui.dragging && (m.x != ui.last_x || m.y != ui.last_y)) {
    ui.view.pan_pixels((m.x - ui.last_x) * L.px_scale, (m.y - ui.last_y) * L.px_scale);
    ui.last_x = m.x;
    ui.last_y = m.y;
    ui.framing = Framing::Free;
  }
  if (in_grains && io.MouseWheel != 0) {
    ui.view.zoom_about(std::pow(1.15, io.MouseWheel), (m.x - L.gx0) * L.px_scale, (m.y - O.caption_h) * L.px_scale);
    ui.framing = Framing::Free;
  }
}

void grains_view(GuiState& st, const GuiLayout& L, const Renderer& renderer, const PlotStyle& style) {
  const OverlayLayout O = overlay_layout(L.gx0, L.gx1 - L.gx0, L.H, style.font_size, true, true,
                                         st.ui.framing == Framing::InnerWall);
  st.ui.caption_h = O.caption_h;
  frame_view(st, L, O);
  mouse(st, L, O);
  // The phase is in the status panel; without it the caption fits over the grains.
  std::string cap = st.cur.name + "   " + caption(st.snap, style.unicode);
  const std::string& ph = st.snap.phase;
  if (!ph.empty() && cap.size() > ph.size() && cap.ends_with(ph)) cap.erase(cap.size() - ph.size());
  draw_overlay(ImGui::GetBackgroundDrawList(), O, cap, renderer.legend(), style);
}

} // namespace couette
