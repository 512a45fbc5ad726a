#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/gui/gui_panels.hpp"

namespace couette::app {

void handle_keys(GuiState& st, const std::vector<int>& keys) {
  // Not while a text field or slider has the keyboard.
  if (ImGui::GetIO().WantCaptureKeyboard) return;
  SimThread& sim = st.sim();
  Ui& ui = st.ui;
  if (ui.fast_forward) { // only Esc, which cancels it
    for (const int key : keys)
      if (key == GLFW_KEY_ESCAPE) stop_fast_forward(st, "cancelled");
    return;
  }
  for (const int key : keys) {
    switch (key) {
      case GLFW_KEY_SPACE: sim.playing() ? sim.pause() : sim.play(); break;
      case GLFW_KEY_S: st.step(); break;
      case GLFW_KEY_R: st.reset(); break;
      case GLFW_KEY_1:
      case GLFW_KEY_2:
      case GLFW_KEY_3:
      case GLFW_KEY_4:
      case GLFW_KEY_5:
      case GLFW_KEY_6: // 5: local order, 6: layer index
        ui.draw.colouring = Colouring(key - GLFW_KEY_1);
        break;
      case GLFW_KEY_F: ui.framing = Framing::Fit; break;
      case GLFW_KEY_I:
        if (st.has_cell()) ui.framing = Framing::InnerWall;
        break;
      case GLFW_KEY_P: ui.show_plots = !ui.show_plots; break;
      case GLFW_KEY_A: st.reset_averages(); break;
      case GLFW_KEY_C: st.want_shot = true; break;
      case GLFW_KEY_K: st.set_classroom(!ui.classroom); break;
      case GLFW_KEY_L: ui.show_layer_map = !ui.show_layer_map; break;
      case GLFW_KEY_T: ui.show_trails = !ui.show_trails; break;
      case GLFW_KEY_D: st.reset_dye(); break;
      case GLFW_KEY_ESCAPE: ui.escape(); break;
      default: break;
    }
  }
}

} // namespace couette::app
