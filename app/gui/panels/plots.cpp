#include <imgui.h>

#include <algorithm>

#include "app/gui/gui_help.hpp"
#include "app/gui/gui_panels.hpp"

namespace couette::app {

// The classroom's three panels: v_theta, nu and mu* against I (profile_plots' order).
inline constexpr unsigned kClassroomPanels = (1u << 0) | (1u << 1) | (1u << 3);

// A "(?)" in the top right corner of each plot, with what it shows.
static void plot_tooltips(const std::vector<PlotRect>& rects) {
  for (const PlotRect& r : rects) {
    const char* text = profile_plot_help(r.index);
    if (!*text) continue;
    ImGui::SetCursorScreenPos(
        ImVec2(r.p0.x + r.size.x - ImGui::CalcTextSize("(?)").x - 2, r.p0.y + 1));
    help_mark(text);
  }
}

static const char* kSeriesHelp =
    "Against the wall's travel since the start (in d): S/P from the inner wall's torque (running "
    "mean), the outer "
    "wall's radius R_o (it moves to keep the pressure P), and the grains' kinetic energy per grain "
    "(mass by area). "
    "The dotted line is the end of the transient (wall travel 100, SPEC \"Protocol\"); grey lines "
    "mark a change of "
    "V_theta, P or mu, after which a new transient starts.";

// S/P, R_o and the kinetic energy against wall travel, side by side.
static void time_series(GuiState& st, ImVec2 p0, ImVec2 size, const PlotStyle& style) {
  const TimeSeries& ts = st.series;
  const double transient = st.cur.scene.num("steady.transient_travel");
  const double start = ts.changes.empty() ? 0.0 : ts.changes.back();
  struct Q {
    const char* title;
    const std::vector<double>* y;
    ImU32 colour;
  };
  const Q qs[] = {{"S / P", &ts.S_over_P, IM_COL32(31, 119, 180, 255)},
                  {"R_o", &ts.Ro, IM_COL32(214, 95, 14, 255)},
                  {"kinetic energy", &ts.ke, IM_COL32(44, 140, 44, 255)}};
  const float gap = 0.5f * style.font_size, w = (size.x - 2 * gap) / 3;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  std::vector<PlotRect> none;
  for (int k = 0; k < 3; ++k) {
    PlotSpec p;
    p.title = qs[k].title;
    p.xlabel = "wall travel / d";
    p.series.push_back({ts.travel, *qs[k].y, qs[k].colour, 1.8f, false, false, ""});
    double lo = 1e300, hi = -1e300;
    for (double v : *qs[k].y) lo = std::min(lo, v), hi = std::max(hi, v);
    if (hi > lo) {
      Series mark{{start + transient, start + transient},
                  {lo, hi},
                  IM_COL32(0, 0, 0, 160),
                  1.2f,
                  true,
                  false,
                  ""};
      p.series.push_back(std::move(mark));
      for (double c : ts.changes)
        p.series.push_back(
            {{c, c}, {lo, hi}, IM_COL32(120, 120, 120, 140), 1.0f, false, false, ""});
    }
    if (k == 2) p.logy = true;
    draw_plot(dl, ImVec2(p0.x + float(k) * (w + gap), p0.y), ImVec2(w, size.y), p, style);
  }
  ImGui::SetCursorScreenPos(ImVec2(p0.x + size.x - ImGui::CalcTextSize("(?)").x - 2, p0.y + 1));
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", kSeriesHelp);
}

void plots_panel(GuiState& st, const GuiLayout& L, const PlotStyle& style) {
  if (L.plots_w <= 0) return;
  ImGui::SetNextWindowPos(ImVec2(L.gx1, 0));
  ImGui::SetNextWindowSize(ImVec2(L.plots_w, L.H));
  ImGui::Begin("radial profiles", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ProfilePlotOptions po = st.ui.profile;
  po.ghost = st.ghost ? &*st.ghost : nullptr;
  po.ghost_label = st.ghost_label;
  if (st.ui.classroom) po.panels = kClassroomPanels;
  else ImGui::Checkbox("nu: first layers (fine bins)", &st.ui.profile.nu_first_layers);
  const ImVec2 p0 = ImGui::GetCursorScreenPos(), avail = ImGui::GetContentRegionAvail();
  // The time series takes the bottom fifth, except in the classroom's three-panel view.
  const float series_h = st.ui.classroom ? 0.0f : std::floor(0.2f * avail.y);
  const ImVec2 prof(avail.x, avail.y - series_h - (series_h > 0 ? 0.5f * style.font_size : 0.0f));
  const std::vector<PlotRect> rects = draw_profile_panels(
      ImGui::GetWindowDrawList(), p0, prof, st.snap, po, style, st.ui.classroom ? 1 : 2);
  if (series_h > 0)
    time_series(st, ImVec2(p0.x, p0.y + avail.y - series_h), ImVec2(avail.x, series_h), style);
  plot_tooltips(rects);
  ImGui::SetCursorScreenPos(p0);
  ImGui::Dummy(avail);
  ImGui::End();
}

} // namespace couette::app
