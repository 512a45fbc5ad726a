// `couette gui`: a scene live in a window (app/gui/), built with COUETTE_BUILD_GUI.
#include <cstdio>
#include <memory>

#include "app/cli/drawing.hpp"
#include "app/gui/gui.hpp"
#include "app/record/headless.hpp"

namespace fs = std::filesystem;

namespace couette::app {

namespace {

// What the command line gives beyond GuiOptions: strings parsed after the command is chosen.
struct GuiArgs {
  GuiOptions options;
  bool headless = false;
  std::string colouring = "velocity";
  std::string size;
};

int gui_command(GuiArgs& a) {
  GuiOptions& go = a.options;
  if (go.scene_path.empty()) go.scene_path = find_default_scene().string();
  try {
    go.colouring = colouring_from_string(a.colouring);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("--colouring: ") + e.what());
  }
  if (!a.size.empty()) parse_size(a.size, go.width, go.height);
  if (a.headless) return headless_demo(go.scene_path, go.sets, go.out_dir.string());
  if (go.scenes_dir == "assets/scenes" && !fs::exists(go.scenes_dir))
    go.scenes_dir = fs::path(go.scene_path).parent_path(); // the picker offers the shipped scenes
  const int code = run_gui(go);
  return code == kExitNoWindow ? kExitBadInput : code;
}

} // namespace

Command add_gui_command(CLI::App& app) {
  auto a = std::make_shared<GuiArgs>();
  GuiOptions& go = a->options;
  auto* gui = app.add_subcommand(
      "gui", "show a scene live in a window (the default command, with the default scene)");
  gui->add_option("scene", go.scene_path,
                  "scene file (TOML); default assets/scenes/couette_R25.toml");
  gui->add_option("--set", go.sets, "override a scene key: section.key=value (repeatable)");
  gui->add_option("--screenshot", go.screenshot, "write a PNG of the window after the last frame");
  gui->add_option("--exit-after", go.exit_after,
                  "run this many frames (of the shear, for a couette scene), then exit");
  gui->add_option("--out", go.out_dir,
                  "folder for screenshots, movies and checkpoints saved from the UI (default out)");
  gui->add_option("--cache", go.cache_dir, "prepared-state cache folder (default out/cache)");
  gui->add_option("--max-fps", go.max_fps, "frames per second at most (default 60; 0: no limit)");
  gui->add_option("--steps-per-frame", go.steps_per_frame,
                  "simulation steps per drawn frame (default 0: as fast as it goes)");
  gui->add_option("--colouring", a->colouring,
                  "velocity, forces, mobilisation, spin, order or layer");
  gui->add_option("--pin", go.pin,
                  "inspect the grain of this id from the start (a click on a grain does the same)");
  gui->add_flag("--trails", go.trails,
                "draw the first three layers' trails in the inner wall's frame (key T)");
  gui->add_flag("--layer-map", go.layer_map, "open the layer map window (key L)");
  gui->add_flag("--inner-wall", go.inner_wall,
                "frame the first layers at the inner wall instead of the whole cell (key I)");
  gui->add_option("--status-json", go.status_json,
                  "write what the window shows to this JSON file every frame (for tests)");
  gui->add_option("--size", a->size, "window size WIDTHxHEIGHT (default 1600x900)");
  gui->add_flag("--classroom", go.classroom,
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
