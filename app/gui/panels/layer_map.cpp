#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui/gui_panels.hpp"
#include "render/layer_map_image.hpp"
#include "render/texture.hpp"

namespace couette::app {

ImVec2 window_point(const GuiState& st, const GuiLayout& L, double x, double y) {
  double px, py;
  st.ui.view.pixel_of(x, y, px, py);
  return ImVec2(L.gx0 + float(px / L.px_scale), st.ui.caption_h + float(py / L.px_scale));
}

// The density of grain centres in the frame co-rotating with the inner wall, averaged like
// the plots (restarted with them): the wall at the bottom, its grains' bumps as the bright row
// at r - Ri = 0, the layers as bright bands above.
void layer_map_panel(GuiState& st, const GuiLayout& L) {
  Ui& ui = st.ui;
  const SnapshotLayerMap& m = st.snap.layer_map;
  if (!ui.show_layer_map || !st.snap.annular || m.n_s == 0) return;
  const float w = std::max(200.0f, L.gx1 - L.gx0 - 20);
  ImGui::SetNextWindowPos(ImVec2(L.gx0 + 10, L.H * 0.62f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(w, L.H * 0.36f), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Layer map: centres in the inner wall's frame", &ui.show_layer_map)) {
    ImGui::End();
    return;
  }
  if (!st.layer_map_texture) st.layer_map_texture = std::make_shared<ImageTexture>();
  // A new picture only when there are new samples (texture uploads cost the software GL).
  if (m.samples != st.layer_map_samples && st.frame % 10 == 0) {
    st.layer_map_texture->update(layer_map_image(m, 8));
    st.layer_map_samples = m.samples;
  }
  ImGui::TextWrapped(
      "density of grain centres, arc along the wall (0 to %.0f d) by r - Ri (%.0f to %.0f d, up), "
      "%lld samples%s; ticks at every d; magma, top = %.2f per d^2",
      m.s_max, m.r_min, m.r_max, m.samples, st.snap.averages_steady ? ", steady" : ", transient",
      layer_map_scale(m));
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float aspect = float(m.s_max / (m.r_max - m.r_min));
  // Fit the height and scroll sideways: the sector is long, the layers are thin.
  const float h = std::max(40.0f, avail.y), iw = h * aspect;
  ImGui::BeginChild("map", ImVec2(0, h + ImGui::GetStyle().ScrollbarSize), false,
                    ImGuiWindowFlags_HorizontalScrollbar);
  ImGui::Image(reinterpret_cast<ImTextureID>(st.layer_map_texture->id()), ImVec2(iw, h));
  ImGui::EndChild();
  ImGui::End();
}

// Paths of the first three layers' grains over the last wall travels, in the wall's frame
// drawn at its present angle: a grain rolling with the wall leaves a dot, a slipping one a
// line pointing forward along the wall (where it was relative to it). Older is fainter.
void trails_overlay(GuiState& st, const GuiLayout& L) {
  if (!st.ui.show_trails || st.snap.trails.empty()) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float thick = std::clamp(float(0.12 * st.ui.view.pixels_per_unit / L.px_scale), 1.0f, 4.0f);
  for (const SnapshotTrail& t : st.snap.trails) {
    const Rgb c = layer_colour(t.layer);
    const std::size_t n = t.x.size();
    ImVec2 prev = window_point(st, L, t.x[0], t.y[0]);
    for (std::size_t k = 1; k < n; ++k) {
      const ImVec2 p = window_point(st, L, t.x[k], t.y[k]);
      const float alpha = 0.15f + 0.85f * float(k) / float(n - 1);
      dl->AddLine(prev, p,
                  ImGui::ColorConvertFloat4ToU32(ImVec4(c.r * 0.8f, c.g * 0.8f, c.b * 0.8f, alpha)),
                  thick);
      prev = p;
    }
  }
}

} // namespace couette::app
