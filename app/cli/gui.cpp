// `couette gui`: a scene live in a window (app/gui/), built with COUETTE_BUILD_GUI.
#include <cstdio>
#include <memory>

#include "app/cli/drawing.hpp"
#include "app/gui/gui.hpp"
#include "app/record/headless.hpp"
#include "sim/number_text.hpp"

namespace fs = std::filesystem;

namespace couette::app {

namespace {

// What the command line gives beyond GuiOptions: strings parsed after the command is chosen.
struct GuiArgs {
  GuiOptions options;
  CLI::App* cli = nullptr;
  bool headless = false;
  bool force = false;
  std::string out = "out"; // window.out_dir, with add_out_option's check of ""
  std::string colouring = "velocity";
  std::string size;
};

// The window's numbers: a negative one would silently mean "no limit", "never" or "no grain".
void check_window_numbers(const GuiArgs& a) {
  const GuiOptions& w = a.options;
  const auto refuse = [](const std::string& what, const std::string& got) {
    throw SceneError(what + " (got " + got + ")");
  };
  if (!(w.max_fps >= 0)) refuse("--max-fps: must be >= 0 (0: no limit)", number_text(w.max_fps));
  if (a.cli->get_option("--exit-after")->count() && w.exit_after < 1)
    refuse("--exit-after: must be a positive number of frames", std::to_string(w.exit_after));
  if (w.steps_per_frame < 0)
    refuse("--steps-per-frame: must be >= 0 (0: as fast as it goes)",
           std::to_string(w.steps_per_frame));
  if (a.cli->get_option("--pin")->count() && w.pin < 0)
    refuse("--pin: must be a grain id, >= 0", std::to_string(w.pin));
}

int gui_command(GuiArgs& a) {
  GuiOptions& window = a.options;
  window.out_dir = a.out;
  check_window_numbers(a);
  if (window.scene_path.empty()) window.scene_path = find_default_scene().string();
  try {
    window.colouring = colouring_from_string(a.colouring);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("--colouring: ") + e.what());
  }
  if (!a.size.empty()) parse_size(a.size, window.width, window.height);
  if (a.headless) {
    // The demo draws its own frames at its own size and length: a window's option given with
    // --headless would be silently ignored (issue 20).
    for (const CLI::Option* opt : a.cli->get_options())
      if (opt->count() && opt->get_name() != "--headless" && opt->get_name() != "scene" &&
          opt->get_name() != "--set" && opt->get_name() != "--out" && opt->get_name() != "--force")
        throw SceneError(opt->get_name() +
                         ": not used by --headless (the headless demo takes a scene, --set, "
                         "--out and --force only)");
    const bool own = !a.cli->get_option("--out")->count() || a.force;
    return headless_demo(window.scene_path, window.sets, window.out_dir.string(), own);
  }
  if (a.force) throw SceneError("--force: only with --headless (a window replaces no run)");
  if (window.scenes_dir == "assets/scenes" && !fs::exists(window.scenes_dir))
    window.scenes_dir =
        fs::path(window.scene_path).parent_path(); // the picker offers the shipped scenes
  const int code = run_gui(window);
  return code == kExitNoWindow ? kExitBadInput : code;
}

} // namespace

Command add_gui_command(CLI::App& app) {
  auto a = std::make_shared<GuiArgs>();
  GuiOptions& window = a->options;
  auto* gui = app.add_subcommand(
      "gui", "show a scene live in a window (the default command, with the default scene)");
  gui->add_option("scene", window.scene_path,
                  "scene file (TOML); default assets/scenes/couette_R25.toml");
  gui->add_option("--set", window.sets, "override a scene key: section.key=value (repeatable)");
  gui->add_option("--screenshot", window.screenshot,
                  "write a PNG of the window after the last frame");
  gui->add_option("--exit-after", window.exit_after,
                  "run this many frames (of the shear, for a couette scene), then exit")
      ->transform(whole_number<decltype(window.exit_after)>());
  a->cli = gui;
  add_out_option(gui, a->out,
                 "folder for screenshots, movies and checkpoints saved from the UI (default out); "
                 "with --headless, the demo's outputs");
  add_force_flag(gui, a->force);
  gui->add_option("--cache", window.cache_dir, "prepared-state cache folder (default out/cache)");
  gui->add_option("--max-fps", window.max_fps,
                  "frames per second at most (default 60; 0: no limit)")
      ->check(finite_number());
  gui->add_option("--steps-per-frame", window.steps_per_frame,
                  "simulation steps per drawn frame (default 0: as fast as it goes)")
      ->transform(whole_number<decltype(window.steps_per_frame)>());
  gui->add_option("--colouring", a->colouring,
                  "velocity, forces, mobilisation, spin, order or layer");
  gui->add_option("--pin", window.pin,
                  "inspect the grain of this id from the start (a click on a grain does the same)")
      ->transform(whole_number<decltype(window.pin)>());
  gui->add_flag("--trails", window.trails,
                "draw the first three layers' trails in the inner wall's frame (key T)");
  gui->add_flag("--layer-map", window.layer_map, "open the layer map window (key L)");
  gui->add_flag("--inner-wall", window.inner_wall,
                "frame the first layers at the inner wall instead of the whole cell (key I)");
  gui->add_option("--ui-scale", window.ui_scale,
                  "text size: a factor on the automatic size (from the window's height)")
      ->check(CLI::Range(0.3, 3.0));
  gui->add_option("--record", window.record,
                  "record a movie of the window (MP4) from the first frame --exit-after counts");
  gui->add_option("--status-json", window.status_json,
                  "write what the window shows to this JSON file every frame (for tests)");
  gui->add_option("--size", a->size, "window size WIDTHxHEIGHT (default 1600x900)");
  gui->add_flag("--classroom", window.classroom,
                "large letters, the whole ring in velocity colours, three plots, status in words");
  gui->add_flag("--headless", a->headless,
                "no window: the headless run of the scene (frames, movie, profiles in --out)");
  return {gui, [a] { return gui_command(*a); }};
}

std::optional<int> open_default_window(const fs::path& scene) {
  if (!display_available()) return std::nullopt;
  GuiOptions d;
  d.scene_path = scene.string();
  d.scenes_dir = scene.parent_path();
  const int code = run_gui(d);
  if (code != kExitNoWindow) return code;
  std::fprintf(stderr, "couette: no window; running headless instead\n");
  return std::nullopt;
}

} // namespace couette::app
