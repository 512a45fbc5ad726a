// --resume DIR of `couette run` and `couette prepare`.
#include <string>

#include "app/cli/commands.hpp"
#include "sim/input_file.hpp"

namespace couette::app {

int resume_command(const CouetteOptions& o) {
  // A checkpoint or a scene given to --resume: say what it is, not "no such folder".
  if (const std::string why = not_a_folder(o.resume, "run folder"); !why.empty())
    throw SceneError(why + " (--resume needs the output folder of an interrupted run)");
  const auto refuse = [](bool given, const char* what) {
    if (given)
      throw SceneError(std::string("--resume: ") + what +
                       " cannot be given (the run continues with the scene, options and folder it "
                       "was started with)");
  };
  refuse(!o.scene_path.empty(), "a scene file");
  refuse(!o.sets.empty(), "--set");
  refuse(!o.out.empty(), "--out");
  refuse(o.steps >= 0, "--steps");
  refuse(o.time >= 0, "--time");
  refuse(!o.from.empty(), "--from");
  refuse(o.until_steady, "--until-steady");
  refuse(o.layer_map, "--layer-map");
  return couette_resume(o);
}

int resume_command(const RunOptions& o) {
  if (o.frames > 0 || !o.movie.empty())
    throw SceneError(
        "--resume: --frames and --movie cannot be given (a resumed run draws no frames)");
  if (!o.cache.empty())
    throw SceneError(
        "--resume: --cache cannot be given (the run keeps the cache it was started with)");
  return resume_command(static_cast<const CouetteOptions&>(o));
}

} // namespace couette::app
