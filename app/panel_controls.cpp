#include <imgui.h>

#include "app/gui_panels.hpp"

namespace couette {

// ImGui 1.86 has no SeparatorText.
static void section(const char* label) {
  ImGui::Spacing();
  ImGui::TextDisabled("%s", label);
  ImGui::Separator();
}

static void run_buttons(GuiState& st) {
  SimThread& sim = st.sim();
  Ui& ui = st.ui;
  if (ImGui::Button(sim.playing() ? "Pause" : "Play")) sim.playing() ? sim.pause() : sim.play();
  ImGui::SameLine();
  if (ImGui::Button("Step")) sim.step_once();
  ImGui::SameLine();
  if (ImGui::Button("Reset")) sim.reset();
  if (ImGui::SliderInt("steps/frame", &ui.steps_per_frame, 0, 2000, ui.steps_per_frame == 0 ? "free" : "%d"))
    sim.set_steps_per_frame(ui.steps_per_frame);
  if (st.snap.annular) {
    // Applied on release: each change restarts the steady-state measurement.
    ImGui::SliderFloat("V_theta", &ui.V_theta, 0.00025f, 2.5f, "%.5g", ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit()) st.set_V(ui.V_theta);
    ImGui::SliderFloat("P", &ui.P, 0.1f, 10.0f, "%.3g", ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit()) st.set_P(ui.P);
  }
}

static void scene_picker(GuiState& st) {
  if (st.scenes.empty()) return;
  const int sel = st.ui.scene_index;
  const std::string label = sel >= 0 ? st.scenes[std::size_t(sel)].stem().string() : st.cur.name;
  if (ImGui::BeginCombo("scene", label.c_str())) {
    for (std::size_t k = 0; k < st.scenes.size(); ++k)
      if (ImGui::Selectable(st.scenes[k].stem().string().c_str(), int(k) == sel)) st.load_scene = int(k);
    ImGui::EndCombo();
  }
}

static void colouring_controls(GuiState& st) {
  DrawOptions& d = st.ui.draw;
  section("Colouring");
  int c = int(d.colouring);
  ImGui::RadioButton("velocity", &c, int(Colouring::Velocity));
  ImGui::SameLine();
  ImGui::RadioButton("force chains", &c, int(Colouring::ForceChains));
  ImGui::RadioButton("mobilisation", &c, int(Colouring::Mobilisation));
  ImGui::SameLine();
  ImGui::RadioButton("spin", &c, int(Colouring::Spin));
  ImGui::RadioButton("order |psi6|", &c, int(Colouring::LocalOrder));
  ImGui::SameLine();
  ImGui::RadioButton("layer", &c, int(Colouring::Layer));
  d.colouring = Colouring(c);
  if (st.snap.annular) {
    ImGui::Checkbox("layer map (L)", &st.ui.show_layer_map);
    ImGui::SameLine();
    ImGui::Checkbox("trails (T)", &st.ui.show_trails);
  }
  if (d.colouring == Colouring::Velocity) {
    ImGui::Checkbox("log scale", &d.velocity_log);
    ImGui::SameLine();
    bool speed = !d.velocity_theta;
    if (ImGui::Checkbox("|v|", &speed)) d.velocity_theta = !speed;
  }
  if (d.colouring == Colouring::Spin)
    ImGui::SliderFloat("spin range", &d.spin_range, 0.0f, 2.0f, d.spin_range <= 0 ? "auto" : "%.3f");
  if (st.snap.annular && !is_full_ring(st.snap.sector)) {
    ImGui::Checkbox("whole ring", &d.replicate);
    ImGui::SameLine();
    ImGui::Checkbox("seams", &d.sector_edges);
  }
}

static void view_controls(GuiState& st) {
  section("View");
  if (ImGui::Button("Fit")) st.ui.framing = Framing::Fit;
  ImGui::SameLine();
  if (ImGui::Button("Inner wall")) st.ui.framing = Framing::InnerWall;
  ImGui::SameLine();
  ImGui::Checkbox("plots", &st.ui.show_plots);
  ImGui::TextDisabled("drag: pan, wheel: zoom");
}

void controls_panel(GuiState& st, const GuiLayout& L) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(L.controls_w, L.H));
  ImGui::Begin("couette", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  run_buttons(st);
  scene_picker(st);
  colouring_controls(st);
  view_controls(st);
  output_panel(st, L);
  status_panel(st);
  ImGui::End();
}

} // namespace couette
