#include "app/gui_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/gui_panels.hpp"
#include "render/image_io.hpp"

namespace couette {

void GuiState::set_V(double V) {
  if (cur.live) sim().run_task([L = cur.live, V](World& w) { L->set_V_theta(w, V); });
  else sim().set_V_theta(V);
}

void GuiState::set_P(double P) {
  if (cur.live) sim().run_task([L = cur.live, P](World& w) { L->set_P(w, P); });
  else sim().set_P(P);
}

void GuiState::reset_averages() {
  if (cur.live) sim().run_task([L = cur.live](World&) { L->reset_averages(); });
}

std::filesystem::path GuiState::output_path(const char* stem, int k, const char* ext) const {
  char b[64];
  std::snprintf(b, sizeof b, "%s_%03d%s", stem, k, ext);
  return opt.out_dir / b;
}

GuiLayout gui_layout(const GuiState& st, float W, float H, int fb_w, int fb_h, double px_scale) {
  GuiLayout L;
  L.W = W, L.H = H, L.fb_w = fb_w, L.fb_h = fb_h, L.px_scale = px_scale;
  L.controls_w = std::min(340.0f, 0.3f * W);
  L.plots_w = st.ui.show_plots ? std::floor(0.36f * W) : 0.0f;
  L.gx0 = L.controls_w;
  L.gx1 = W - L.plots_w;
  return L;
}

} // namespace couette
