#pragma once
// The interactive window: GLFW + Dear ImGui around the Renderer, driving a SimThread.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "app/sim_thread.hpp"
#include "render/renderer.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette {

struct GuiOptions {
  std::string scene_path;                  // empty: the first scene of scenes_dir, else defaults
  std::vector<std::string> sets;           // "section.key=value" overrides for the first scene
  std::filesystem::path scenes_dir = "assets/scenes"; // what the scene picker offers
  std::filesystem::path out_dir = "out";   // screenshots, movies and checkpoints from the UI
  std::filesystem::path screenshot;        // with exit_after: written after the last frame
  int exit_after = 0;                      // frames to run before exiting; 0: until closed
  int width = 1600, height = 900;
  bool start_playing = true;
  Colouring colouring = Colouring::Velocity;
  // How a scene becomes a World (default: the box and collision builders of sim/builders.hpp).
  std::function<World(const Scene&)> build;
  // How a snapshot is made (default: fill_snapshot; the measurement code adds profiles).
  SimThread::SnapshotFn fill;
  SimThread::StepHook after_step;
  // Runs on the simulation thread when "reset averages" is pressed; empty: button disabled.
  SimThread::Task reset_averages;
  // Saves a checkpoint of the world to the path; empty: button disabled.
  std::function<void(const World&, const std::filesystem::path&)> save_checkpoint;
};

// Opens the window and runs until it is closed (or exit_after frames). Returns the process
// exit code: 0, or 1 after printing a one-line error (no display, no GL 3.3, bad scene, ...).
int run_gui(const GuiOptions&);

} // namespace couette
