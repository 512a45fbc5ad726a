#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "app/gui/gui_panels.hpp"
#include "render/layer_map_image.hpp"
#include "render/steadiness.hpp"
#include "render/texture.hpp"

namespace couette::app {

ImVec2 window_point(const GuiState& st, const GuiLayout& L, double x, double y) {
  double px, py;
  st.ui.view.pixel_of(x, y, px, py);
  return ImVec2(L.gx0 + float(px / L.px_scale), st.ui.caption_h + float(py / L.px_scale));
}

float layer_map_band(const GuiState& st, const GuiLayout& L) {
  const bool open = st.ui.show_layer_map && st.snap.annular && st.snap.layer_map.n_s > 0;
  return open ? std::floor(0.3f * L.H) : 0.0f;
}

// The density of grain centres in the frame co-rotating with the inner wall, averaged like
// the plots (restarted with them): the wall at the bottom, its grains' bumps as the bright row
// at r - Ri = 0, the layers as bright bands above.
void layer_map_panel(GuiState& st, const GuiLayout& L) {
  Ui& ui = st.ui;
  const SnapshotLayerMap& m = st.snap.layer_map;
  if (!ui.show_layer_map || !st.snap.annular || m.n_s == 0) return;
  // Docked in the band under the grains that the fitted ring leaves free (layer_map_band).
  const float h = layer_map_band(st, L);
  ImGui::SetNextWindowPos(ImVec2(L.gx0, L.H - h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(L.gx1 - L.gx0, h), ImGuiCond_Always);
  if (!ImGui::Begin("Layer map: centres in the inner wall's frame", &ui.show_layer_map,
                    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                        ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoCollapse)) {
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
      m.s_max, m.r_min, m.r_max, m.samples,
      (std::string(", ") + steadiness(st.snap).word()).c_str(), layer_map_scale(m));
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float aspect = float(m.s_max / (m.r_max - m.r_min));
  // The whole map in the space left, no scrolling: as wide as it fits, its height to match.
  const float iw = std::max(1.0f, std::min(avail.x, std::max(20.0f, avail.y) * aspect));
  ImGui::Image(reinterpret_cast<ImTextureID>(st.layer_map_texture->id()), ImVec2(iw, iw / aspect));
  ImGui::End();
}

// Paths of the first three layers' grains over the last wall travels, in the wall's frame
// drawn at its present angle: a grain rolling with the wall leaves a dot, a slipping one a
// line pointing forward along the wall (where it was relative to it). Older is fainter.
void trails_overlay(GuiState& st, const GuiLayout& L) {
  if (!st.ui.show_trails || st.snap.trails.empty()) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  // Never thinner than 2.5 px, over a white halo: the whole ring's zoom made them 1 px of dark
  // colour over dark grains, invisible.
  const float thick = std::clamp(float(0.12 * st.ui.view.pixels_per_unit / L.px_scale), 2.5f, 4.0f);
  for (const SnapshotTrail& t : st.snap.trails) {
    const Rgb c = layer_colour(t.layer);
    const std::size_t n = t.x.size();
    ImVec2 prev = window_point(st, L, t.x[0], t.y[0]);
    for (std::size_t k = 1; k < n; ++k) {
      const ImVec2 p = window_point(st, L, t.x[k], t.y[k]);
      const float alpha = 0.15f + 0.85f * float(k) / float(n - 1);
      dl->AddLine(prev, p, ImGui::ColorConvertFloat4ToU32(ImVec4(1, 1, 1, 0.8f * alpha)),
                  thick + 2);
      dl->AddLine(prev, p,
                  ImGui::ColorConvertFloat4ToU32(ImVec4(c.r * 0.8f, c.g * 0.8f, c.b * 0.8f, alpha)),
                  thick);
      prev = p;
    }
  }
}

} // namespace couette::app
