#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/gui_panels.hpp"

namespace couette {

static bool key_pressed(int glfw_key) {
  return !ImGui::GetIO().WantCaptureKeyboard && ImGui::IsKeyPressed(glfw_key, false);
}

void handle_keys(GuiState& st) {
  SimThread& sim = st.sim();
  Ui& ui = st.ui;
  if (key_pressed(GLFW_KEY_SPACE)) sim.playing() ? sim.pause() : sim.play();
  if (key_pressed(GLFW_KEY_S)) sim.step_once();
  if (key_pressed(GLFW_KEY_R)) sim.reset();
  for (int k = 0; k < 6; ++k) // 5: local order, 6: layer index
    if (key_pressed(GLFW_KEY_1 + k)) ui.draw.colouring = Colouring(k);
  if (key_pressed(GLFW_KEY_L)) ui.show_layer_map = !ui.show_layer_map;
  if (key_pressed(GLFW_KEY_T)) ui.show_trails = !ui.show_trails;
  if (key_pressed(GLFW_KEY_ESCAPE)) ui.pinned = -1;
  if (key_pressed(GLFW_KEY_F)) ui.framing = Framing::Fit;
  if (key_pressed(GLFW_KEY_I)) ui.framing = Framing::InnerWall;
  if (key_pressed(GLFW_KEY_P)) ui.show_plots = !ui.show_plots;
  if (key_pressed(GLFW_KEY_A)) st.reset_averages();
  if (key_pressed(GLFW_KEY_C)) st.want_shot = true;
}

} // namespace couette
