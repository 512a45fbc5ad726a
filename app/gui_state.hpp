#pragma once
// What the window's panels share: the running scene, the latest snapshot, and the UI's own
// state. Panels (app/gui_panels.hpp) read and change it; run_gui (app/gui.cpp) owns it and acts
// on the requests they leave in it (load a scene, take a screenshot) once per frame.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/gui.hpp"
#include "app/live_couette.hpp"
#include "app/sim_thread.hpp"
#include "render/image_io.hpp"
#include "render/plots.hpp"
#include "render/renderer.hpp"
#include "sim/scene.hpp"
#include "sim/snapshot.hpp"

namespace couette {


// One scene running: its simulation thread and, for the annular cell, the protocol that the
// thread drives (prepare or load, then shear and measure). The UI reaches `live` only through
// tasks queued on the thread.
struct Session {
  Scene scene;
  std::string name;
  std::shared_ptr<app::LiveCouette> live;
  std::unique_ptr<SimThread> sim;
};

enum class Framing { Fit, InnerWall, Free };

// Everything the window shows and the user controls, outside the simulation.
struct Ui {
  DrawOptions draw;
  ProfilePlotOptions profile;
  bool show_plots = true;
  Framing framing = Framing::Fit;
  View view;
  float V_theta = 1, P = 1;
  int steps_per_frame = 0;
  std::string message; // last user-facing event or error
  int scene_index = -1;
  int screenshots = 0, movies = 0, checkpoints = 0;
  bool dragging = false; // panning the grains with the mouse
  double last_x = 0, last_y = 0;
  // The wall's structure (app/panel_layer_map.cpp, panel_inspector.cpp)
  bool show_layer_map = false, show_trails = false;
  std::int64_t pinned = -1;         // id of the inspected grain, -1: none
  bool follow = true;               // keep the pinned grain at the centre of the view
  bool pick = false;                // a click without drag asks for the grain under it
  double pick_x = 0, pick_y = 0;    // at this world point
  float caption_h = 0;              // the grains' view starts below the caption band
};

// The frame's layout in window coordinates: controls on the left, plots on the right, grains
// between.
struct GuiLayout {
  float W = 0, H = 0;
  float controls_w = 0, plots_w = 0;
  float gx0 = 0, gx1 = 0; // the grains' columns
  double px_scale = 1;
  int fb_w = 1, fb_h = 1;
};

class ImageTexture;

struct GuiState {
  explicit GuiState(const GuiOptions& o) : opt(o) {}
  const GuiOptions& opt;
  std::vector<std::filesystem::path> scenes; // what the scene picker offers
  Ui ui;
  Session cur;
  Snapshot snap;
  std::uint64_t seen = 0;
  bool first_snapshot = true;
  // A couette scene is "ready" once prepared (or loaded); a box or collision at once.
  bool ready = false;
  double fps = 0;
  std::uint64_t frame = 0;

  std::unique_ptr<MovieWriter> movie;
  std::shared_ptr<ImageTexture> layer_map_texture;
  long long layer_map_samples = -1; // of the texture's picture
  int movie_w = 0, movie_h = 0;

  // Requests the panels leave for run_gui, acted on after the panels.
  int load_scene = -1;   // index into scenes
  bool want_shot = false;

  SimThread& sim() { return *cur.sim; }
  // Drive changes through the protocol for a couette scene (they restart its averages).
  void set_V(double V);
  void set_P(double P);
  void reset_averages();
  // OUT/stem_NNN.ext
  std::filesystem::path output_path(const char* stem, int k, const char* ext) const;
};

} // namespace couette
