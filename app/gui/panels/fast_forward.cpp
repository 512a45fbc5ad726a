#include <imgui.h>

#include <cstdio>

#include "app/gui/gui_help.hpp"
#include "app/gui/gui_panels.hpp"
#include "render/steadiness.hpp"

namespace couette::app {

// Full speed: no slow motion, no steps-per-frame budget, playing; what was set comes back
// when it ends (Ui keeps the settings, only the simulation's are changed).
void start_fast_forward(GuiState& st) {
  if (!st.has_cell() || st.ui.fast_forward) return;
  Ui& ui = st.ui;
  ui.fast_forward = true;
  ui.ff_t0 = st.clock();
  ui.ff_travel0 = st.snap.travel_since_change;
  st.sim().set_time_rate(0);
  st.sim().set_steps_per_frame(0);
  st.sim().play();
  st.steady_estimate.restart(); // the rate undrawn is not the rate drawn
}

void stop_fast_forward(GuiState& st, const char* why) {
  Ui& ui = st.ui;
  if (!ui.fast_forward) return;
  ui.fast_forward = false;
  st.sim().set_time_rate(ui.time_rate);
  st.sim().set_steps_per_frame(ui.steps_per_frame);
  st.steady_estimate.restart();
  char b[160];
  std::snprintf(b, sizeof b, "fast-forward %s: %.0f d of wall travel in %s", why,
                st.snap.travel_since_change - ui.ff_travel0,
                duration_words(st.clock() - ui.ff_t0).c_str());
  ui.message = b;
}

void fast_forward_panel(GuiState& st, const GuiLayout& L) {
  const Steadiness sd = steadiness(st.snap);
  if (sd.steady()) return stop_fast_forward(st, "done, the flow is steady");
  const float fs = ImGui::GetFontSize();
  ImGui::SetNextWindowPos(ImVec2(0.5f * L.W, 0.4f * L.H), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(L.W - 2 * fs, 30 * fs), 0));
  ImGui::Begin("Fast-forward to steady", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::TextWrapped("Running at full speed without drawing until the flow is steady.");
  ImGui::ProgressBar(float(sd.fraction()), ImVec2(-1, 0), sd.label().c_str());
  st.note_widget("ff_progress");
  const double sec = st.steady_estimate.shown();
  if (std::isfinite(sec)) ImGui::Text("about %s left", duration_words(sec).c_str());
  else ImGui::Text("%.0f d of wall travel left", sd.travel_left());
  ImGui::Text("%s so far", duration_words(st.clock() - st.ui.ff_t0).c_str());
  if (ImGui::Button("Cancel (Esc)")) stop_fast_forward(st, "cancelled");
  st.note_widget("ff_cancel");
  ImGui::End();
}

} // namespace couette::app
