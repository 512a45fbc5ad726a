// The drawing half of app/cli/drawing.hpp in the core-only build (COUETTE_BUILD_RENDER=OFF):
// nothing to draw with, so whatever would draw says so before anything runs (exit 2).
#include "app/cli/drawing.hpp"

namespace couette::app {

void install_drawing() {}

std::unique_ptr<FrameRecorder> make_frame_recorder(const RunOptions& o,
                                                   const std::filesystem::path&,
                                                   const std::string&) {
  const RunOptions plain;
  if (o.frames > 0 || !o.movie.empty() || o.size != plain.size || o.colouring != plain.colouring)
    throw SceneError(
        "--frames, --movie, --size, --colouring: this couette is built without rendering "
        "(configure with -DCOUETTE_BUILD_RENDER=ON)");
  return nullptr;
}

int default_command(bool) {
  throw SceneError(
      "no command: the default demo draws frames, and this couette is built without rendering; "
      "see couette --help for prepare, run, sweep");
}

} // namespace couette::app
