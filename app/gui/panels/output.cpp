#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "app/gui/gui_help.hpp"
#include "app/gui/gui_panels.hpp"
#include "render/gl_loader.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"
#include "sim/checkpoint.hpp"

namespace couette {

namespace fs = std::filesystem;

inline constexpr int kMovieFps = 30;

// The framebuffer rectangle a movie or screenshot takes: the whole window, or the grains'
// columns alone (even sizes: libx264's 4:2:0 needs them).
struct Crop {
  int x = 0, y = 0, w = 1, h = 1;
};
static Crop output_crop(const GuiState& st, const GuiLayout& L) {
  if (!st.ui.output_view_only) return {0, 0, L.fb_w, L.fb_h};
  const int x0 = int(std::lround(L.gx0 * L.px_scale)), x1 = int(std::lround(L.gx1 * L.px_scale));
  return {x0, 0, std::max(2, (x1 - x0) & ~1), std::max(2, L.fb_h & ~1)};
}

static void start_movie(GuiState& st, const GuiLayout& L) {
  try {
    const Crop c = output_crop(st, L);
    const fs::path p = st.output_path("movie", st.ui.movies++, ".mp4");
    st.movie = std::make_unique<MovieWriter>(p, c.w, c.h, kMovieFps);
    st.movie_w = c.w;
    st.movie_h = c.h;
    st.movie_t0 = st.clock();
    st.movie_frames = 0;
    st.ui.message = "recording " + p.string();
  } catch (const std::exception& e) { st.ui.message = e.what(); }
}

static void stop_movie(GuiState& st) {
  try {
    const int n = st.movie->close();
    const double secs = st.clock() - st.movie_t0;
    char b[96];
    std::snprintf(b, sizeof b, " (%d frames, %.1f s recorded, plays in real time)", n, secs);
    st.ui.message = "wrote " + st.movie->path().string() + b;
    std::fprintf(stderr, "couette: wrote %s\n", st.movie->path().string().c_str());
  } catch (const std::exception& e) { st.ui.message = e.what(); }
  st.movie.reset();
}

static void save_checkpoint(GuiState& st) {
  const fs::path p = st.output_path("checkpoint", st.ui.checkpoints++, ".ckpt");
  // Saved on the simulation thread between steps: the state is consistent.
  if (st.cur.live) {
    st.sim().run_task([L = st.cur.live, p](World& w) { L->save_checkpoint(w, p); });
  } else {
    st.sim().run_task([sc = st.cur.scene, p](World& w) {
      CheckpointIO::save(w, Checkpoint{sc, R"({"source":"gui"})"}, p.string());
    });
  }
  st.ui.message = "checkpoint " + p.string();
}

void output_panel(GuiState& st, const GuiLayout& L) {
  section("Output");
  if (ImGui::Button("Screenshot")) st.want_shot = true;
  ImGui::SameLine();
  if (!st.movie) {
    if (ImGui::Button("Record movie")) start_movie(st, L);
  } else if (ImGui::Button("Stop movie")) {
    stop_movie(st);
  }
  ImGui::SameLine();
  if (ImGui::Button("Checkpoint")) save_checkpoint(st);
  if (!st.ui.classroom) {
    ImGui::BeginDisabled(st.movie != nullptr);
    ImGui::Checkbox("grains only (no panels)", &st.ui.output_view_only);
    ImGui::EndDisabled();
  }
  if (st.movie) {
    const double secs = st.clock() - st.movie_t0;
    const bool blink = std::fmod(secs, 1.0) < 0.6;
    const float r = 0.35f * ImGui::GetFontSize();
    const ImVec2 p = ImGui::GetCursorScreenPos();
    ImGui::GetWindowDrawList()->AddCircleFilled(ImVec2(p.x + r, p.y + 0.5f * ImGui::GetFontSize()),
                                                r, IM_COL32(220, 15, 15, blink ? 255 : 90));
    ImGui::Dummy(ImVec2(2.4f * r, ImGui::GetFontSize()));
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.85f, 0.05f, 0.05f, 1), "REC %d:%02d", int(secs) / 60,
                       int(secs) % 60);
    ImGui::SameLine();
    ImGui::TextDisabled("%s", st.movie->path().filename().string().c_str());
  }
  if (!st.ui.classroom) {
    if (st.has_cell() && ImGui::Button("Reset averages")) st.reset_averages();
    ImGui::TextDisabled(
        "keys: space play/pause, S step, R reset,\n1-4 colouring, F fit, I inner wall, P plots,\nA "
        "reset averages, C screenshot, K classroom,\nEsc unpin");
  }
}

void record_outputs(GuiState& st, const GuiLayout& L, bool last) {
  const Crop c = output_crop(st, L);
  if (st.movie) {
    if (c.w != st.movie_w || c.h != st.movie_h) {
      st.ui.message = "window resized: movie stopped";
      try {
        st.movie->close();
      } catch (const std::exception& e) { st.ui.message = e.what(); }
      st.movie.reset();
    } else {
      // Timed to the wall clock: as many frames as 30 per second of recording call for, so a
      // slow window repeats a frame and a fast one skips one, and the movie plays in real time.
      const int due = int((st.clock() - st.movie_t0) * kMovieFps) + 1;
      try {
        if (due > st.movie_frames) {
          const RgbImage img = read_framebuffer(c.x, c.y, c.w, c.h);
          for (; st.movie_frames < due; ++st.movie_frames) st.movie->write(img);
        }
      } catch (const std::exception& e) {
        st.ui.message = e.what();
        st.movie.reset();
      }
    }
  }
  const bool scripted = last && !st.opt.screenshot.empty();
  if (st.want_shot || scripted) {
    st.want_shot = false;
    const fs::path p =
        scripted ? st.opt.screenshot : st.output_path("screenshot", st.ui.screenshots++, ".png");
    try {
      if (p.has_parent_path()) fs::create_directories(p.parent_path());
      write_png(p, read_framebuffer(c.x, c.y, c.w, c.h));
      st.ui.message = "wrote " + p.string();
      if (!scripted) std::fprintf(stderr, "couette: wrote %s\n", p.string().c_str());
    } catch (const std::exception& e) {
      if (scripted) throw;
      st.ui.message = e.what();
    }
  }
}

} // namespace couette
