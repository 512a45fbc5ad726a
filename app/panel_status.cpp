#include <imgui.h>

#include <algorithm>

#include "app/gui_panels.hpp"

namespace couette {

void status_panel(GuiState& st) {
  const Snapshot& snap = st.snap;
  SimThread& sim = st.sim();
  ImGui::Spacing();
  ImGui::TextDisabled("Status");
  ImGui::Separator();
  ImGui::Text("%s%s", snap.phase.c_str(), sim.playing() || !st.ready ? "" : "  (paused)");
  ImGui::Text("t = %.3f   step %llu", snap.time, static_cast<unsigned long long>(snap.step));
  if (snap.annular) {
    const bool preparing = !st.ready;
    ImGui::ProgressBar(float(std::clamp(snap.steady_progress, 0.0, 1.0)), ImVec2(-1, 0),
                       preparing ? "preparation" : "steady state (transient, then measurement)");
    if (!preparing) {
      ImGui::Text("wall travel %.2f   V_theta %.4g", snap.wall_travel, snap.V_theta);
      ImGui::Text("S = %.4f   Ro = %.3f", snap.S, snap.Ro);
      ImGui::TextDisabled("S: inner-wall torque, mean since reset");
      ImGui::Text("%d profile samples", snap.profiles.samples);
      const std::string avg = averages_label(snap);
      if (snap.averages_steady) ImGui::TextWrapped("%s", avg.c_str());
      else ImGui::TextColored(ImVec4(0.75f, 0.2f, 0.1f, 1), "%s", avg.c_str());
      if (snap.slip_samples > 0) {
        ImGui::Text("slip at the wall (first layer, running means):");
        ImGui::Text("  v_theta / V_theta = %.3f", snap.slip_v);
        ImGui::Text("  spin %.4f, wall %.4f", snap.slip_spin, snap.wall_spin);
      }
    } else {
      ImGui::Text("Ro = %.3f   P = %.3g", snap.Ro, snap.P);
    }
  }
  ImGui::Text("%.0f steps/s   %.3g particle-steps/s", snap.steps_per_second, snap.particle_steps_per_second);
  ImGui::Text("%zu grains, %zu contacts   %.0f fps", snap.x.size(), snap.contacts.size(), ImGui::GetIO().Framerate);
  if (!snap.note.empty()) ImGui::TextWrapped("%s", snap.note.c_str());
  const std::string err = sim.error();
  if (!err.empty()) ImGui::TextColored(ImVec4(0.8f, 0.1f, 0.1f, 1), "%s", err.c_str());
  if (!st.ui.message.empty()) ImGui::TextWrapped("%s", st.ui.message.c_str());
}

} // namespace couette
