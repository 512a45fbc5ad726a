#pragma once
// The one seam between `couette` and how it was built. What needs render/
// (COUETTE_BUILD_RENDER) or the window (COUETTE_BUILD_GUI) is declared here and defined twice:
// once in the file built with that part and once in the file built without it, which refuses
// with exit 2 or does nothing. app/CMakeLists.txt picks the files, so no other file of cli/ asks
// how it was built:
//   render/:    drawing.cpp and demo.cpp, else no_drawing.cpp
//   the window: gui.cpp, else no_gui.cpp
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/commands.hpp"
#include "sim/snapshot.hpp"

namespace couette::app {

// At start, before GLFW or OSMesa load Mesa: the core share, and the layer-map painter of
// record/ for `run --layer-map`. Nothing without render/.
void install_drawing();

// The frames and movie of `couette run`, drawn on their own thread.
class FrameRecorder {
public:
  virtual ~FrameRecorder() = default;
  virtual void add(const Snapshot& s) = 0;
  // Waits for the drawing; unless quiet, says on stderr what was written where.
  virtual void finish(bool quiet) = 0;
};
// Checked before anything runs: null when neither --frames nor --movie is given; SceneError on
// a bad value or, built without render/, on either; OutputError where the recorder cannot start
// (ffmpeg missing, no OSMesa).
std::unique_ptr<FrameRecorder> make_frame_recorder(const RunOptions& o,
                                                   const std::filesystem::path& out,
                                                   const std::string& title);

// No command: the default scene in a window where one opens (unless `headless`), else the
// headless demo. Built without render/: SceneError.
int default_command(bool headless);

// The window on `scene` where a display exists: its exit code; nullopt where no window opened
// (with a message if a display was there) or the build has none (gui.cpp, no_gui.cpp).
std::optional<int> open_default_window(const std::filesystem::path& scene);

// Built with render/ only (drawing.cpp, demo.cpp), for gui.cpp:
// --size WIDTHxHEIGHT of `run` and `gui`.
void parse_size(const std::string& size, int& width, int& height);
// The headless demo: prepare (or load the cache), shear a few wall travels, frames + movie with
// the plots beside the grains, profiles and summary in out_dir. `replace`: out_dir is the demo's
// own (out/ of the default command) or --force was given; else a run already there is refused.
int headless_demo(const std::string& scene_path, const std::vector<std::string>& sets,
                  const std::string& out_dir, bool replace);

} // namespace couette::app
