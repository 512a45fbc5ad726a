// The drawing half of app/cli/drawing.hpp, built with render/: the recorder of record/.
#include "app/cli/drawing.hpp"

#include <cstdio>
#include <sstream>

#include "app/record/headless.hpp"
#include "sim/atomic_file.hpp"
#include "sim/input_file.hpp"

namespace fs = std::filesystem;

namespace couette::app {

void install_drawing() {
  share_cores_with_software_gl(); // before GLFW or OSMesa load Mesa
  set_layer_map_painter(write_layer_map_png);
}

void parse_size(const std::string& size, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream ss(size);
  if (!(ss >> w >> x >> h) || x != 'x' || !ss.eof() || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw SceneError("--size: expected WIDTHxHEIGHT between 16 and 8192, e.g. 1280x720 (got '" +
                     size + "')");
  width = w;
  height = h;
}

namespace {

// The frame options of `run`, checked before anything runs (exit 2 on a bad value).
RecordOptions record_options(const RunOptions& o, const fs::path& out, const std::string& title) {
  if (o.frames < 0) throw SceneError("--frames: must be a positive number of steps");
  RecordOptions r;
  r.out_dir = out;
  r.frames = o.frames > 0;
  r.movie = o.movie;
  if (!o.movie.empty()) {
    // ffmpeg picks the format from the name, and would block on a FIFO or fail after the run.
    std::error_code ec;
    if (fs::exists(o.movie, ec))
      if (const std::string why = not_a_regular_file(o.movie, "movie file"); !why.empty())
        throw SceneError("--movie: " + why);
    if (fs::path(o.movie).extension() != ".mp4")
      throw SceneError("--movie: expected a file name ending in .mp4 (got '" + o.movie + "')");
  }
  parse_size(o.size, r.width, r.height);
  try {
    r.frame.draw.colouring = colouring_from_string(o.colouring);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("--colouring: ") + e.what());
  }
  r.frame.plots = o.plots;
  r.frame.inner_wall_zoom = o.inner_wall;
  r.frame.title = title;
  return r;
}

class Recorder final : public FrameRecorder {
public:
  Recorder(const RecordOptions& r, const fs::path& out, std::string movie)
      : out_(out), movie_(std::move(movie)), pngs_(r.frames), rec_(r) {}
  void add(const Snapshot& s) override { rec_.add(s); }
  void finish(bool quiet) override {
    const int n = rec_.finish();
    if (quiet) return;
    std::fprintf(stderr, "couette: %d frames", n);
    if (pngs_) std::fprintf(stderr, " in %s", (out_ / "frames").string().c_str());
    if (!movie_.empty()) std::fprintf(stderr, "%s%s", pngs_ ? " and " : " in ", movie_.c_str());
    std::fprintf(stderr, " (drawing took %.1f s on its own thread)\n", rec_.busy_seconds());
  }

private:
  fs::path out_;
  std::string movie_;
  bool pngs_;
  AsyncRecorder rec_;
};

} // namespace

std::unique_ptr<FrameRecorder> make_frame_recorder(const RunOptions& o, const fs::path& out,
                                                   const std::string& title) {
  // --size and --colouring are checked even without frames: a typo must not pass unseen.
  const RecordOptions r = record_options(o, out, title);
  if (o.frames <= 0 && o.movie.empty()) return nullptr;
  try {
    return std::make_unique<Recorder>(r, out, o.movie);
  } catch (const SceneError&) { throw; } catch (const std::runtime_error& e) {
    // ffmpeg missing, an output folder that cannot be made, no OSMesa: nothing has run yet.
    throw OutputError(e.what());
  }
}

} // namespace couette::app
