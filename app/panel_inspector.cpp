#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui_panels.hpp"
#include "sim/structure.hpp"

namespace couette {

namespace {

// Index of the grain whose disk holds (x, y), or -1.
long grain_at(const Snapshot& s, double x, double y) {
  long best = -1;
  double best_d = 1e300;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double d = std::hypot(s.x[i] - x, s.y[i] - y);
    if (d < s.r[i] && d < best_d) best = long(i), best_d = d;
  }
  return best;
}

long index_of(const Snapshot& s, std::int64_t id) {
  for (std::size_t i = 0; i < s.id.size(); ++i)
    if (s.id[i] == id) return long(i);
  return -1;
}

std::uint32_t id_or_index(const Snapshot& s, std::uint32_t i) { return i < s.id.size() ? s.id[i] : i; }

// The pinned grain's disk outlined and its contacts over the grains, thick by normal force,
// red where sliding.
void highlight(const GuiState& st, const GuiLayout& L, std::size_t i) {
  const Snapshot& s = st.snap;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float ppu = float(st.ui.view.pixels_per_unit / L.px_scale);
  double fmax = 0;
  for (const SnapshotContact& c : s.contacts)
    if (c.i == i || c.j == i) fmax = std::max<double>(fmax, c.fn);
  for (const SnapshotContact& c : s.contacts) {
    if (c.i != i && c.j != i) continue;
    const ImU32 col = c.sliding ? IM_COL32(235, 30, 35, 255) : IM_COL32(20, 20, 20, 255);
    const float w = 1.5f + 4.0f * float(fmax > 0 ? c.fn / fmax : 0);
    dl->AddLine(window_point(st, L, c.x0, c.y0), window_point(st, L, c.x1, c.y1), col, w);
  }
  dl->AddCircle(window_point(st, L, s.x[i], s.y[i]), s.r[i] * ppu + 1.5f, IM_COL32(255, 140, 0, 255), 32, 3.0f);
}

void table(const Snapshot& s, std::size_t i) {
  const double x = s.x[i], y = s.y[i], r = std::hypot(x, y);
  const double vr = r > 0 ? (x * s.vx[i] + y * s.vy[i]) / r : 0, vt = r > 0 ? (x * s.vy[i] - y * s.vx[i]) / r : 0;
  ImGui::Text("diameter %.3f d   %s", 2 * s.r[i], s.kind[i] == GrainKind::Free ? "flowing" : "wall grain");
  if (s.annular) {
    ImGui::Text("r - Ri = %.3f d   layer %d", r - s.Ri, s.kind[i] == GrainKind::Free ? int(s.layer.size() > i ? s.layer[i] : 0) : 0);
    ImGui::Text("v_theta = %.4f (%.3f V_theta)   v_r = %.4f", vt, s.V_theta != 0 ? vt / s.V_theta : 0.0, vr);
  } else {
    ImGui::Text("v = (%.4f, %.4f)", s.vx[i], s.vy[i]);
  }
  ImGui::Text("spin %.4f   |psi6| %s", s.spin[i], s.order.size() > i && s.order[i] >= 0 ? std::to_string(s.order[i]).substr(0, 5).c_str() : "-");
  int n = 0;
  for (const SnapshotContact& c : s.contacts) n += c.i == i || c.j == i;
  ImGui::Text("%d contacts (force on this grain: -fn n + ft t)", n);
  if (n == 0 || !ImGui::BeginTable("contacts", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) return;
  for (const char* h : {"with", "fn", "ft", "|ft|/mu fn", "sliding"}) ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (const SnapshotContact& c : s.contacts) {
    if (c.i != i && c.j != i) continue;
    const std::uint32_t other = c.i == i ? c.j : c.i;
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::Text("%u%s", id_or_index(s, other), s.kind[other] == GrainKind::Free ? "" : " (wall)");
    ImGui::TableNextColumn();
    ImGui::Text("%.4f", c.fn);
    ImGui::TableNextColumn();
    ImGui::Text("%+.4f", c.ft);
    ImGui::TableNextColumn();
    ImGui::Text("%.3f", c.mobilised);
    ImGui::TableNextColumn();
    ImGui::Text("%s", c.sliding ? "yes" : "");
  }
  ImGui::EndTable();
}

} // namespace

void inspector_panel(GuiState& st, const GuiLayout& L) {
  Ui& ui = st.ui;
  const Snapshot& s = st.snap;
  if (std::exchange(ui.pick, false)) {
    const long k = grain_at(s, ui.pick_x, ui.pick_y);
    if (k >= 0) ui.pinned = id_or_index(s, std::uint32_t(k));
  }
  if (ui.pinned < 0) return;
  const long i = index_of(s, ui.pinned);
  if (i < 0) return; // not in this snapshot (another scene): keep the pin, show nothing
  if (ui.follow) {
    ui.view.cx = s.x[std::size_t(i)];
    ui.view.cy = s.y[std::size_t(i)];
    if (ui.framing != Framing::Free) ui.framing = Framing::Free;
  }
  highlight(st, L, std::size_t(i));
  ImGui::SetNextWindowPos(ImVec2(L.gx1 - 10, st.ui.caption_h + 10), ImGuiCond_FirstUseEver, ImVec2(1, 0));
  bool open = true;
  char title[64];
  std::snprintf(title, sizeof title, "Grain %lld###inspector", static_cast<long long>(ui.pinned));
  if (ImGui::Begin(title, &open, ImGuiWindowFlags_AlwaysAutoResize)) {
    table(s, std::size_t(i));
    ImGui::Checkbox("follow it", &ui.follow);
    ImGui::SameLine();
    ImGui::TextDisabled("Esc unpins");
  }
  ImGui::End();
  if (!open) ui.pinned = -1;
}

} // namespace couette
