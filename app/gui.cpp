#include "app/gui.hpp"

// glad before GLFW: GLFW must not pull in a system GL header of its own.
#include "render/gl_loader.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "app/live_couette.hpp"
#include "app/sim_thread.hpp"
#include "render/image_io.hpp"
#include "render/offscreen.hpp"
#include "render/plots.hpp"
#include "sim/threads.hpp"
#include "sim/checkpoint.hpp"
#include "sim/scene.hpp"

namespace couette {

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> list_scenes(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// ImGui 1.86 has no SeparatorText.
void section(const char* label) {
  ImGui::Spacing();
  ImGui::TextDisabled("%s", label);
  ImGui::Separator();
}

struct GlfwSession {
  bool ok = false;
  GlfwSession() {
    glfwSetErrorCallback([](int, const char* what) { std::fprintf(stderr, "couette: GLFW: %s\n", what); });
    ok = glfwInit() == GLFW_TRUE;
  }
  ~GlfwSession() {
    if (ok) glfwTerminate();
  }
};

// Everything the window shows and the user controls, outside the simulation.
struct Ui {
  DrawOptions draw;
  ProfilePlotOptions profile;
  bool show_plots = true;
  enum class Framing { Fit, InnerWall, Free } framing = Framing::Fit;
  View view;
  float V_theta = 1, P = 1;
  int steps_per_frame = 0;
  std::string message; // last user-facing event or error
  int scene_index = -1;
  int screenshots = 0, movies = 0, checkpoints = 0;
};

// One scene running: its simulation thread and, for the annular cell, the protocol that the
// thread drives (prepare or load, then shear and measure). The UI reaches `live` only through
// tasks queued on the thread.
struct Session {
  Scene scene;
  std::string name;
  std::shared_ptr<app::LiveCouette> live;
  std::unique_ptr<SimThread> sim;
};

// Labels the shortcuts in the controls, so the keys are discoverable where the buttons are.
bool key_pressed(const ImGuiIO& io, int glfw_key) { return !io.WantCaptureKeyboard && ImGui::IsKeyPressed(glfw_key, false); }

} // namespace

int run_gui(const GuiOptions& opt) {
  try {
    // The scene and its world first: a bad scene is reported before any window appears.
    const std::vector<fs::path> scenes = list_scenes(opt.scenes_dir);
    Ui ui;
    ui.draw.colouring = opt.colouring;
    ui.steps_per_frame = opt.steps_per_frame;
    app::LiveOptions live_opt;
    live_opt.cache_dir = opt.cache_dir;
    auto load = [&](const std::string& path, const std::vector<std::string>& sets) {
      Session ss;
      ss.scene = path.empty() ? default_scene() : load_scene(path);
      for (const auto& a : sets) ss.scene.set(a);
      // The window draws on one core; the simulation gets the others (at least one).
      if (ss.scene.integer("run.threads") == 0)
        ss.scene.set("run.threads=" + std::to_string(std::max(1, default_threads() - 1)));
      ss.name = path.empty() ? "default scene" : fs::path(path).stem().string();
      ss.sim = app::start_simulation(ss.scene, live_opt, ss.live);
      ss.sim->set_steps_per_frame(ui.steps_per_frame);
      return ss;
    };
    std::string first = opt.scene_path;
    if (first.empty() && !scenes.empty()) first = scenes.front().string();
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      std::error_code ec;
      if (!first.empty() && fs::equivalent(scenes[k], first, ec)) ui.scene_index = int(k);
    }
    Session cur = load(first, opt.sets);
    // References into `cur`, which a scene change move-assigns: they follow it.
    std::string& scene_name = cur.name;
    std::unique_ptr<SimThread>& sim = cur.sim;

    GlfwSession glfw;
    if (!glfw.ok) {
      std::fprintf(stderr, "couette: cannot open a window (no display?); `couette --headless` or `couette run --frames` draw offscreen\n");
      return kExitNoWindow;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* win = glfwCreateWindow(opt.width, opt.height, "couette", nullptr, nullptr);
    if (!win) {
      std::fprintf(stderr, "couette: cannot create a GL 3.3 core window; `couette --headless` draws offscreen\n");
      return kExitNoWindow;
    }
    glfwMakeContextCurrent(win);
    glfwSwapInterval(opt.exit_after > 0 ? 0 : 1); // a scripted run need not wait for vsync
    load_gl(reinterpret_cast<GLADloadfunc>(glfwGetProcAddress));

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // the layout is fixed by code, nothing to remember
    const PlotStyle style = load_plot_font(16);
    ImGui::StyleColorsLight();
    ImGui::GetStyle().WindowRounding = 4;
    ImGui_ImplGlfw_InitForOpenGL(win, true);
    if (!ImGui_ImplOpenGL3_Init("#version 330 core"))
      throw std::runtime_error("the ImGui OpenGL3 backend does not start on this context");

    int result = 0;
    {
      Renderer renderer;
      Snapshot snap;
      std::uint64_t seen = 0;
      std::unique_ptr<MovieWriter> movie;
      int movie_w = 0, movie_h = 0;
      if (opt.start_playing) sim->play();
      sim->request_snapshot();
      bool first_snapshot = true;
      int frame = 0;
      bool dragging = false;
      double last_x = 0, last_y = 0;

      int shear_frames = 0; // frames drawn since the cell was ready (exit_after counts these)
      const auto t_start = std::chrono::steady_clock::now();
      std::chrono::steady_clock::time_point t_counted{};
      std::uint64_t step_counted = 0;
      auto next_frame = std::chrono::steady_clock::now();

      while (!glfwWindowShouldClose(win)) {
        const auto frame_start = std::chrono::steady_clock::now();
        glfwPollEvents();
        sim->request_snapshot();
        if (sim->latest(snap, seen) && first_snapshot) {
          first_snapshot = false;
          if (snap.annular) ui.V_theta = float(snap.V_theta), ui.P = float(snap.P);
        }
        // A couette scene is "ready" once prepared (or loaded); a box or collision at once.
        const bool ready = !cur.live || (snap.phase.rfind("preparing", 0) != 0 && snap.phase != "starting" && !first_snapshot);
        auto set_V = [&](double V) {
          if (cur.live) sim->run_task([L = cur.live, V](World& w) { L->set_V_theta(w, V); });
          else sim->set_V_theta(V);
        };
        auto set_P = [&](double P) {
          if (cur.live) sim->run_task([L = cur.live, P](World& w) { L->set_P(w, P); });
          else sim->set_P(P);
        };
        int fbw, fbh, ww, wh;
        glfwGetFramebufferSize(win, &fbw, &fbh);
        glfwGetWindowSize(win, &ww, &wh);
        const double px_scale = ww > 0 ? double(fbw) / ww : 1.0;

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();

        // Layout (window coordinates): controls on the left, plots on the right, grains between.
        const float W = float(ww), H = float(wh);
        const float controls_w = std::min(340.0f, 0.3f * W);
        const float plots_w = ui.show_plots ? std::floor(0.36f * W) : 0.0f;
        const float gx0 = controls_w, gx1 = W - plots_w;

        // ---- controls
        ImGui::SetNextWindowPos(ImVec2(0, 0));
        ImGui::SetNextWindowSize(ImVec2(controls_w, H));
        ImGui::Begin("couette", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
        if (ImGui::Button(sim->playing() ? "Pause" : "Play")) sim->playing() ? sim->pause() : sim->play();
        ImGui::SameLine();
        if (ImGui::Button("Step")) sim->step_once();
        ImGui::SameLine();
        if (ImGui::Button("Reset")) sim->reset();
        if (ImGui::SliderInt("steps/frame", &ui.steps_per_frame, 0, 2000, ui.steps_per_frame == 0 ? "free" : "%d"))
          sim->set_steps_per_frame(ui.steps_per_frame);
        if (snap.annular) {
          // Applied on release: each change restarts the steady-state measurement.
          ImGui::SliderFloat("V_theta", &ui.V_theta, 0.00025f, 2.5f, "%.5g", ImGuiSliderFlags_Logarithmic);
          if (ImGui::IsItemDeactivatedAfterEdit()) set_V(ui.V_theta);
          ImGui::SliderFloat("P", &ui.P, 0.1f, 10.0f, "%.3g", ImGuiSliderFlags_Logarithmic);
          if (ImGui::IsItemDeactivatedAfterEdit()) set_P(ui.P);
        }
        if (!scenes.empty()) {
          const std::string label = ui.scene_index >= 0 ? scenes[std::size_t(ui.scene_index)].stem().string() : scene_name;
          if (ImGui::BeginCombo("scene", label.c_str())) {
            for (std::size_t k = 0; k < scenes.size(); ++k) {
              if (ImGui::Selectable(scenes[k].stem().string().c_str(), int(k) == ui.scene_index)) {
                try {
                  Session next = load(scenes[k].string(), {});
                  movie.reset();
                  cur = std::move(next);
                  shear_frames = 0;
                  ui.scene_index = int(k);
                  seen = 0;
                  first_snapshot = true;
                  ui.framing = Ui::Framing::Fit;
                  if (opt.start_playing) sim->play();
                  ui.message = "loaded " + scene_name;
                } catch (const std::exception& e) {
                  ui.message = e.what();
                }
              }
            }
            ImGui::EndCombo();
          }
        }
        section("Colouring");
        int c = int(ui.draw.colouring);
        ImGui::RadioButton("velocity", &c, int(Colouring::Velocity));
        ImGui::SameLine();
        ImGui::RadioButton("force chains", &c, int(Colouring::ForceChains));
        ImGui::RadioButton("mobilisation", &c, int(Colouring::Mobilisation));
        ImGui::SameLine();
        ImGui::RadioButton("spin", &c, int(Colouring::Spin));
        ui.draw.colouring = Colouring(c);
        if (ui.draw.colouring == Colouring::Velocity) {
          ImGui::Checkbox("log scale", &ui.draw.velocity_log);
          ImGui::SameLine();
          bool speed = !ui.draw.velocity_theta;
          if (ImGui::Checkbox("|v|", &speed)) ui.draw.velocity_theta = !speed;
        }
        if (ui.draw.colouring == Colouring::Spin)
          ImGui::SliderFloat("spin range", &ui.draw.spin_range, 0.0f, 2.0f, ui.draw.spin_range <= 0 ? "auto" : "%.3f");
        if (snap.annular && !is_full_ring(snap.sector)) {
          ImGui::Checkbox("whole ring", &ui.draw.replicate);
          ImGui::SameLine();
          ImGui::Checkbox("seams", &ui.draw.sector_edges);
        }
        section("View");
        if (ImGui::Button("Fit")) ui.framing = Ui::Framing::Fit;
        ImGui::SameLine();
        if (ImGui::Button("Inner wall")) ui.framing = Ui::Framing::InnerWall;
        ImGui::SameLine();
        ImGui::Checkbox("plots", &ui.show_plots);
        ImGui::TextDisabled("drag: pan, wheel: zoom");
        section("Output");
        auto stamp = [&](const char* stem, int k, const char* ext) {
          char b[64];
          std::snprintf(b, sizeof b, "%s_%03d%s", stem, k, ext);
          return opt.out_dir / b;
        };
        bool want_shot = false;
        if (ImGui::Button("Screenshot")) want_shot = true;
        // Shortcuts (not while a text field or slider has the keyboard).
        if (key_pressed(io, GLFW_KEY_SPACE)) sim->playing() ? sim->pause() : sim->play();
        if (key_pressed(io, GLFW_KEY_S)) sim->step_once();
        if (key_pressed(io, GLFW_KEY_R)) sim->reset();
        for (int k = 0; k < 4; ++k)
          if (key_pressed(io, GLFW_KEY_1 + k)) ui.draw.colouring = Colouring(k);
        if (key_pressed(io, GLFW_KEY_F)) ui.framing = Ui::Framing::Fit;
        if (key_pressed(io, GLFW_KEY_I)) ui.framing = Ui::Framing::InnerWall;
        if (key_pressed(io, GLFW_KEY_P)) ui.show_plots = !ui.show_plots;
        if (key_pressed(io, GLFW_KEY_A) && cur.live) sim->run_task([L = cur.live](World&) { L->reset_averages(); });
        if (key_pressed(io, GLFW_KEY_C)) want_shot = true;
        ImGui::SameLine();
        if (!movie) {
          if (ImGui::Button("Record movie")) {
            try {
              const fs::path p = stamp("movie", ui.movies++, ".mp4");
              movie = std::make_unique<MovieWriter>(p, fbw, fbh, 30);
              movie_w = fbw;
              movie_h = fbh;
              ui.message = "recording " + p.string();
            } catch (const std::exception& e) {
              ui.message = e.what();
            }
          }
        } else if (ImGui::Button("Stop movie")) {
          try {
            const int n = movie->close();
            ui.message = "wrote " + movie->path().string() + " (" + std::to_string(n) + " frames)";
          } catch (const std::exception& e) {
            ui.message = e.what();
          }
          movie.reset();
        }
        ImGui::SameLine();
        if (ImGui::Button("Checkpoint")) {
          const fs::path p = stamp("checkpoint", ui.checkpoints++, ".ckpt");
          // Saved on the simulation thread between steps: the state is consistent.
          if (cur.live) {
            sim->run_task([L = cur.live, p](World& w) { L->save_checkpoint(w, p); });
          } else {
            sim->run_task([sc = cur.scene, p](World& w) { CheckpointIO::save(w, Checkpoint{sc, R"({"source":"gui"})"}, p.string()); });
          }
          ui.message = "checkpoint " + p.string();
        }
        ImGui::BeginDisabled(!cur.live);
        if (ImGui::Button("Reset averages")) sim->run_task([L = cur.live](World&) { L->reset_averages(); });
        ImGui::EndDisabled();
        ImGui::TextDisabled("keys: space play/pause, S step, R reset,\n1-4 colouring, F fit, I inner wall, P plots,\nA reset averages, C screenshot");

        section("Status");
        ImGui::Text("%s%s", snap.phase.c_str(), sim->playing() || !ready ? "" : "  (paused)");
        ImGui::Text("t = %.3f   step %llu", snap.time, static_cast<unsigned long long>(snap.step));
        if (snap.annular) {
          const bool preparing = !ready;
          ImGui::ProgressBar(float(std::clamp(snap.steady_progress, 0.0, 1.0)), ImVec2(-1, 0),
                             preparing ? "preparation" : "steady state (transient, then measurement)");
          if (!preparing) {
            ImGui::Text("wall travel %.2f   V_theta %.4g", snap.wall_travel, snap.V_theta);
            ImGui::Text("S = %.4f   Ro = %.3f", snap.S, snap.Ro);
            ImGui::TextDisabled("S: inner-wall torque, mean since reset");
            ImGui::Text("%d profile samples", snap.profiles.samples);
          } else {
            ImGui::Text("Ro = %.3f   P = %.3g", snap.Ro, snap.P);
          }
        }
        ImGui::Text("%.0f steps/s   %.3g particle-steps/s", snap.steps_per_second, snap.particle_steps_per_second);
        ImGui::Text("%zu grains, %zu contacts   %.0f fps", snap.x.size(), snap.contacts.size(), io.Framerate);
        if (!snap.note.empty()) ImGui::TextWrapped("%s", snap.note.c_str());
        const std::string err = sim->error();
        if (!err.empty()) ImGui::TextColored(ImVec4(0.8f, 0.1f, 0.1f, 1), "%s", err.c_str());
        if (!ui.message.empty()) ImGui::TextWrapped("%s", ui.message.c_str());
        ImGui::End();

        // ---- plots
        if (ui.show_plots) {
          ImGui::SetNextWindowPos(ImVec2(gx1, 0));
          ImGui::SetNextWindowSize(ImVec2(plots_w, H));
          ImGui::Begin("radial profiles", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
          ImGui::Checkbox("nu: first layers (fine bins)", &ui.profile.nu_first_layers);
          const ImVec2 p0 = ImGui::GetCursorScreenPos(), avail = ImGui::GetContentRegionAvail();
          draw_profile_panels(ImGui::GetWindowDrawList(), p0, avail, snap, ui.profile, style, 2);
          ImGui::Dummy(avail);
          ImGui::End();
        }

        // ---- grains: view, mouse
        const int vx = int(std::lround(gx0 * px_scale)), vw = std::max(1, int(std::lround((gx1 - gx0) * px_scale)));
        if (ui.framing == Ui::Framing::Fit) ui.view = fit_view(snap, vx, 0, vw, fbh, ui.draw.replicate);
        else if (ui.framing == Ui::Framing::InnerWall) ui.view = inner_wall_view(snap, vx, 0, vw, fbh);
        ui.view.x = vx;
        ui.view.width = vw;
        ui.view.height = std::max(1, fbh);
        const ImVec2 m = io.MousePos;
        const bool in_grains = m.x >= gx0 && m.x < gx1 && m.y >= 0 && m.y < H && !io.WantCaptureMouse;
        if (in_grains && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) dragging = true, last_x = m.x, last_y = m.y;
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging = false;
        if (dragging && (m.x != last_x || m.y != last_y)) {
          ui.view.pan_pixels((m.x - last_x) * px_scale, (m.y - last_y) * px_scale);
          last_x = m.x;
          last_y = m.y;
          ui.framing = Ui::Framing::Free;
        }
        if (in_grains && io.MouseWheel != 0) {
          ui.view.zoom_about(std::pow(1.15, io.MouseWheel), (m.x - gx0) * px_scale, m.y * px_scale);
          ui.framing = Ui::Framing::Free;
        }

        // Legend and caption over the grains.
        ImDrawList* bg = ImGui::GetBackgroundDrawList();
        const float fs = style.font_size;
        draw_legend(bg, ImVec2(gx0 + 0.6f * fs, H - 5.0f * fs), ImVec2(std::min(26.0f * fs, gx1 - gx0 - 1.2f * fs), 4.3f * fs),
                    renderer.legend(), style);
        // The phase is in the status panel; without it the caption fits over the grains.
        std::string cap = scene_name + "   " + caption(snap, style.unicode);
        if (!snap.phase.empty() && cap.size() > snap.phase.size() && cap.ends_with(snap.phase))
          cap.erase(cap.size() - snap.phase.size());
        bg->AddText(style.font, fs, ImVec2(gx0 + 0.6f * fs, 0.4f * fs), style.text, cap.c_str());

        ImGui::Render();
        glViewport(0, 0, fbw, fbh);
        glClearColor(0.9f, 0.9f, 0.89f, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        renderer.draw(snap, ui.view, ui.draw);
        glViewport(0, 0, fbw, fbh);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

        ++frame;
        if (ready) {
          if (shear_frames == 0) t_counted = std::chrono::steady_clock::now(), step_counted = snap.step;
          ++shear_frames;
        }
        const bool last = opt.exit_after > 0 && shear_frames >= opt.exit_after;
        if (opt.exit_after > 0 && !sim->error().empty()) {
          // A scripted run (CI) must end, not wait for a user to read the error.
          std::fprintf(stderr, "couette: %s\n", sim->error().c_str());
          result = 1;
          break;
        }
        if (movie) {
          if (fbw != movie_w || fbh != movie_h) {
            ui.message = "window resized: movie stopped";
            try { movie->close(); } catch (const std::exception& e) { ui.message = e.what(); }
            movie.reset();
          } else {
            try { movie->write(read_framebuffer(0, 0, fbw, fbh)); }
            catch (const std::exception& e) { ui.message = e.what(); movie.reset(); }
          }
        }
        if (want_shot || (last && !opt.screenshot.empty())) {
          const fs::path p = last && !opt.screenshot.empty() ? opt.screenshot : stamp("screenshot", ui.screenshots++, ".png");
          try {
            if (p.has_parent_path()) fs::create_directories(p.parent_path());
            write_png(p, read_framebuffer(0, 0, fbw, fbh));
            ui.message = "wrote " + p.string();
          } catch (const std::exception& e) {
            if (last) throw;
            ui.message = e.what();
          }
        }
        glfwSwapBuffers(win);
        if (opt.max_fps > 0) {
          // At most max_fps, and idle at least as long as the frame took: with a software
          // rasteriser a frame costs ~100 ms of CPU, and drawing flat out took ~40 % of the
          // simulation's rate on two cores (the idle half gives it back); on a GPU a frame
          // costs a millisecond or two and only the max_fps cap matters.
          next_frame += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / opt.max_fps));
          const auto now = std::chrono::steady_clock::now();
          next_frame = std::max(next_frame, now + (now - frame_start));
          std::this_thread::sleep_until(next_frame);
        }
        if (last) {
          // The window path's figures for the benchmarks (tests/bench/RESULTS.md): frames per
          // second and the simulation's rate while drawing, over the counted frames.
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_counted).count();
          const std::size_t n_free = std::size_t(std::count(snap.kind.begin(), snap.kind.end(), GrainKind::Free));
          const double sps = el > 0 ? double(snap.step - step_counted) / el : 0;
          std::fprintf(stderr, "couette: %d frames in %.2f s: %.1f fps; simulation %.0f steps/s, %.3g particle-steps/s (%zu grains); %.1f s in all\n",
                       shear_frames, el, el > 0 ? (shear_frames - 1) / el : 0.0, sps, sps * double(n_free), n_free,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
          break;
        }
      }
      if (movie) movie->close();
    } // GL objects go before the context
    sim.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(win);
    return result;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return 2; // bad input, as for every command
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return 1;
  }
}

} // namespace couette
