#include <imgui.h>

#include <filesystem>

#include "app/gui_panels.hpp"
#include "render/gl_loader.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"
#include "sim/checkpoint.hpp"

namespace couette {

namespace fs = std::filesystem;

static void start_movie(GuiState& st, int w, int h) {
  try {
    const fs::path p = st.output_path("movie", st.ui.movies++, ".mp4");
    st.movie = std::make_unique<MovieWriter>(p, w, h, 30);
    st.movie_w = w;
    st.movie_h = h;
    st.ui.message = "recording " + p.string();
  } catch (const std::exception& e) {
    st.ui.message = e.what();
  }
}

static void stop_movie(GuiState& st) {
  try {
    const int n = st.movie->close();
    st.ui.message = "wrote " + st.movie->path().string() + " (" + std::to_string(n) + " frames)";
  } catch (const std::exception& e) {
    st.ui.message = e.what();
  }
  st.movie.reset();
}

static void save_checkpoint(GuiState& st) {
  const fs::path p = st.output_path("checkpoint", st.ui.checkpoints++, ".ckpt");
  // Saved on the simulation thread between steps: the state is consistent.
  if (st.cur.live) {
    st.sim().run_task([L = st.cur.live, p](World& w) { L->save_checkpoint(w, p); });
  } else {
    st.sim().run_task([sc = st.cur.scene, p](World& w) { CheckpointIO::save(w, Checkpoint{sc, R"({"source":"gui"})"}, p.string()); });
  }
  st.ui.message = "checkpoint " + p.string();
}

void output_panel(GuiState& st, const GuiLayout& L) {
  ImGui::Spacing();
  ImGui::TextDisabled("Output");
  ImGui::Separator();
  if (ImGui::Button("Screenshot")) st.want_shot = true;
  ImGui::SameLine();
  if (!st.movie) {
    if (ImGui::Button("Record movie")) {
      start_movie(st, L.fb_w, L.fb_h);
    }
  } else if (ImGui::Button("Stop movie")) {
    stop_movie(st);
  }
  ImGui::SameLine();
  if (ImGui::Button("Checkpoint")) save_checkpoint(st);
  ImGui::BeginDisabled(!st.cur.live);
  if (ImGui::Button("Reset averages")) st.reset_averages();
  ImGui::EndDisabled();
  ImGui::TextDisabled("keys: space play/pause, S step, R reset,\n1-4 colouring, F fit, I inner wall, P plots,\nA reset averages, C screenshot");
}

void record_outputs(GuiState& st, const GuiLayout& L, bool last) {
  const int fbw = L.fb_w, fbh = L.fb_h;
  if (st.movie) {
    if (fbw != st.movie_w || fbh != st.movie_h) {
      st.ui.message = "window resized: movie stopped";
      try { st.movie->close(); } catch (const std::exception& e) { st.ui.message = e.what(); }
      st.movie.reset();
    } else {
      try { st.movie->write(read_framebuffer(0, 0, fbw, fbh)); }
      catch (const std::exception& e) { st.ui.message = e.what(); st.movie.reset(); }
    }
  }
  const bool scripted = last && !st.opt.screenshot.empty();
  if (st.want_shot || scripted) {
    st.want_shot = false;
    const fs::path p = scripted ? st.opt.screenshot : st.output_path("screenshot", st.ui.screenshots++, ".png");
    try {
      if (p.has_parent_path()) fs::create_directories(p.parent_path());
      write_png(p, read_framebuffer(0, 0, fbw, fbh));
      st.ui.message = "wrote " + p.string();
    } catch (const std::exception& e) {
      if (scripted) throw;
      st.ui.message = e.what();
    }
  }
}

} // namespace couette
