#include "app/gui/gui_state.hpp"

#include "sim/contact_census.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <chrono>
#include <cstdio>

#include <imgui.h>

#include "app/gui/gui_panels.hpp"
#include "render/image_io.hpp"

namespace couette::app {

void GuiState::set_V(double V) {
  if (cur.live) sim().run_task([L = cur.live, V](World& w) { L->set_V_theta(w, V); });
  else sim().set_V_theta(V);
}

void GuiState::set_P(double P) {
  if (cur.live) sim().run_task([L = cur.live, P](World& w) { L->set_P(w, P); });
  else sim().set_P(P);
}

void GuiState::set_mu(double mu) {
  if (cur.live) sim().run_task([L = cur.live, mu](World& w) { L->set_mu(w, mu); });
  else sim().run_task([mu](World& w) { w.set_friction(mu); });
}

void GuiState::step() {
  std::uint64_t n = 1;
  if (ui.step_size == Ui::StepSize::N) n = std::uint64_t(std::max(1, ui.step_n));
  const double dt = snap.step > 0 ? snap.time / double(snap.step) : 0;
  if (ui.step_size == Ui::StepSize::WallTravel && snap.V_theta > 0 && dt > 0)
    n = std::max<std::uint64_t>(1, std::uint64_t(std::ceil(1.0 / (snap.V_theta * dt))));
  sim().step_n(n);
}

void GuiState::set_classroom(bool on) {
  ui.classroom = on;
  if (on) {
    ui.draw.colouring = Colouring::Velocity;
    ui.draw.replicate = true;
    ui.draw.sector_edges = false;
    ui.framing = Framing::Fit;
    ui.show_plots = true;
  }
}

void GuiState::count_pinned_on_world() {
  if (ui.pinned_id < 0 || sim().playing()) return;
  WorldCount& c = *world_count;
  if (c.id == ui.pinned_id && c.step == snap.step) return;
  c.id = ui.pinned_id, c.step = snap.step, c.contacts = -1;
  sim().run_task([wc = world_count, id = ui.pinned_id](World& w) {
    const auto& ids = w.grains().id;
    long long n = 0;
    for (const Pair& p : w.pairs())
      if (is_contact(p) && (ids[p.i] == id || ids[p.j] == id)) ++n;
    wc->contacts = n;
  });
}

void GuiState::note_widget(const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  widgets[name] = {a.x, a.y, b.x - a.x, b.y - a.y};
}

double GuiState::clock() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void TimeSeries::add(const Snapshot& s) {
  if (!s.annular) return;
  if (s.wall_travel < last) { // the drive changed: the run restarted its travel
    offset += last;
    changes.push_back(offset);
  }
  if (s.wall_travel == last) return;
  last = s.wall_travel;
  double e = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (s.kind[i] != GrainKind::Free) continue;
    // Mass by the disk's area, the mean diameter's grain weighing 1 (SPEC units).
    const double mi = 4.0 * double(s.r[i]) * double(s.r[i]);
    e += 0.5 * mi * (double(s.vx[i]) * s.vx[i] + double(s.vy[i]) * s.vy[i]);
    ++n;
  }
  travel.push_back(offset + s.wall_travel);
  S_over_P.push_back(s.P > 0 ? s.S / s.P : s.S);
  Ro.push_back(s.Ro);
  ke.push_back(n ? e / double(n) : 0);
  // A long lesson: keep the last few thousand points.
  if (travel.size() > 4000)
    for (auto* v : {&travel, &S_over_P, &Ro, &ke}) v->erase(v->begin(), v->begin() + 1000);
}

void GuiState::reset() {
  const bool playing = sim().playing();
  sim().reset();
  if (playing) sim().play();
}

void GuiState::reset_averages() {
  if (cur.live) sim().run_task([L = cur.live](World&) { L->reset_averages(); });
}

std::filesystem::path GuiState::output_path(const char* stem, int k, const char* ext) const {
  char b[64];
  std::snprintf(b, sizeof b, "%s_%03d%s", stem, k, ext);
  // Absolute, so the message says where the file went whatever the working directory was.
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(opt.out_dir / b, ec);
  return ec ? opt.out_dir / b : p;
}

float GuiState::text_pixels(float window_h) const {
  const float automatic = ui.classroom ? std::max(18.0f, 0.027f * window_h)
                                       : std::clamp(0.0175f * window_h, 13.0f, 20.0f);
  return automatic * std::clamp(ui.ui_scale, 0.3f, 3.0f);
}

GuiLayout gui_layout(const GuiState& st, float W, float H, int fb_w, int fb_h, double px_scale) {
  GuiLayout L;
  L.W = W, L.H = H, L.fb_w = fb_w, L.fb_h = fb_h, L.px_scale = px_scale;
  // Wide enough for the longest row of controls at this text size (rows of buttons wrap).
  L.controls_w = std::min((st.ui.classroom ? 15.5f : 19.0f) * st.ui.font_px, 0.3f * W);
  // Panels belong to the scene: a box or a collision has no profiles to plot.
  L.plots_w =
      st.ui.show_plots && st.has_cell() ? std::floor((st.ui.classroom ? 0.30f : 0.36f) * W) : 0.0f;
  L.gx0 = L.controls_w;
  L.gx1 = W - L.plots_w;
  return L;
}

} // namespace couette::app
