#include <imgui.h>

#include "app/gui_panels.hpp"

namespace couette {

void plots_panel(GuiState& st, const GuiLayout& L, const PlotStyle& style) {
  if (!st.ui.show_plots) return;
  ImGui::SetNextWindowPos(ImVec2(L.gx1, 0));
  ImGui::SetNextWindowSize(ImVec2(L.plots_w, L.H));
  ImGui::Begin("radial profiles", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::Checkbox("nu: first layers (fine bins)", &st.ui.profile.nu_first_layers);
  const ImVec2 p0 = ImGui::GetCursorScreenPos(), avail = ImGui::GetContentRegionAvail();
  draw_profile_panels(ImGui::GetWindowDrawList(), p0, avail, st.snap, st.ui.profile, style, 2);
  ImGui::Dummy(avail);
  ImGui::End();
}

} // namespace couette
