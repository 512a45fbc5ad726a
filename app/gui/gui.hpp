#pragma once
// The interactive window: GLFW + Dear ImGui around the Renderer, driving a SimThread.
#include <filesystem>
#include <string>
#include <vector>

#include "render/renderer.hpp"

namespace couette::app {

// run_gui's exit code when no window can be opened (no display, no GL 3.3): the default
// command then runs headless instead.
inline constexpr int kExitNoWindow = 4;

struct GuiOptions {
  std::string scene_path;        // empty: the first scene of scenes_dir, else defaults
  std::vector<std::string> sets; // "section.key=value" overrides for the first scene
  std::filesystem::path scenes_dir = "assets/scenes"; // what the scene picker offers
  std::filesystem::path out_dir = "out";         // screenshots, movies and checkpoints from the UI
  std::filesystem::path cache_dir = "out/cache"; // prepared states of couette scenes
  std::filesystem::path screenshot;              // with exit_after: written after the last frame
  std::filesystem::path status_json; // written every frame (app/status_json.hpp), for tests
  std::filesystem::path record;      // a movie of the window from the first frame exit_after counts
  // Frames to run before exiting; 0: until closed. For a couette scene the count starts once
  // the cell is prepared (or loaded from the cache), so the picture shows the shear.
  int exit_after = 0;
  int width = 1600, height = 900;
  // Frames per second at most (0: no limit). A software GL (llvmpipe, Xvfb) has no vsync and
  // would otherwise draw as fast as it can, taking the cores the simulation needs.
  double max_fps = 60;
  bool start_playing = true;
  int steps_per_frame = 0; // 0: as fast as the simulation goes
  Colouring colouring = Colouring::Velocity;
  bool classroom = false; // start in the classroom preset (GuiState::set_classroom)
  double ui_scale = 1;    // text size: a factor on the automatic size (from the window height)
  // The wall's structure at start (also from the keyboard and mouse): a pinned grain's id
  // (-1: none), the trails, the layer map window.
  long long pin = -1;
  bool trails = false, layer_map = false;
  bool inner_wall = false; // start framed on the first layers at the inner wall (key I)
};

// Opens the window and runs until it is closed (or exit_after frames). Returns the process
// exit code: 0; kExitNoWindow; 2 after a one-line error about the scene; 1 after one about
// anything else (a blow-up in a scripted run, no GL 3.3, ...).
int run_gui(const GuiOptions&);

} // namespace couette::app
