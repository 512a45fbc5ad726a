#include "app/run/cell_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/prepared_cache.hpp"
#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

int couette_resume(const CouetteOptions& o) {
  const fs::path dir(o.resume);
  const fs::path file = dir / "checkpoint.ckpt";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw SceneError(dir.string() + ": --resume needs the output folder of a run (no such folder)");
  if (!fs::exists(file, ec)) {
    std::string status;
    try {
      std::ifstream in(dir / "summary.json");
      status = json::parse(in).value("status", std::string());
    } catch (const std::exception&) {}
    throw SceneError(file.string() + ": no periodic checkpoint to resume from" +
                     (status.empty()
                          ? std::string()
                          : " (the run in this folder ended with status \"" + status + "\")"));
  }
  const OutputFolderGuard guard(dir.string());
  Checkpoint ck;
  World w = CheckpointIO::load(file.string(), &ck);
  const std::string name = file.string();
  const CheckpointState st = decode_checkpoint_state(ck.state, name);
  const std::string &command = st.context.command, &stage = st.context.stage;
  if (!o.resume_as.empty() && command != o.resume_as && (command == "run" || command == "prepare"))
    throw SceneError(dir.string() + ": holds an interrupted `couette " + command + "`, not a " +
                     o.resume_as + " (continue it with: couette " + command + " --resume " +
                     dir.string() + ")");
  Scene scene = ck.scene;
  scene.source = st.context.scene_source;
  try {
    scene.validate();
  } catch (const SceneError& e) {
    throw CheckpointError(name + ": checkpoint's scene is invalid (" + e.what() + ")");
  }
  if (!w.walls().present) throw CheckpointError(name + ": checkpoint holds no annular cell");
  Progress pr(o.quiet, scene.num("output.progress_every"));
  if (!o.quiet)
    pr.note("couette: resuming " + command + " (" + stage + ") from " + name + " at step " +
            std::to_string(w.step_count()));
  if (command == "prepare" && stage == "preparation")
    return prepare_body(w, scene, o, dir, pr, st.context.layout, &st, name);
  if (command != "run" || (stage != "preparation" && stage != "shear"))
    throw CheckpointError(name + ": checkpoint's protocol state is of an unknown command or stage");
  CouetteOptions as_started = o; // the options the interrupted run was started with
  as_started.until_steady = st.context.until_steady;
  as_started.layer_map = st.context.layer_map;
  as_started.cache_dir = st.context.cache;
  ShearStart start;
  if (stage == "preparation") {
    const std::exception_ptr stopped = stopped_by([&] {
      const auto rep =
          prepare_world(w, scene, pr, dir, "", run_context(as_started, scene), &st, name);
      const fs::path cache = as_started.cache_dir.empty()
                                 ? fs::path()
                                 : prepared_cache_path(scene, as_started.cache_dir);
      finish_preparation(w, scene, dir, rep, st.wall_seconds, cache, pr, start);
    });
    if (stopped) {
      pr.done();
      return stopped_preparing(stopped, scene, dir);
    }
  } else {
    start = st.context.start;
  }
  const auto res = stage == "shear" ? shear(w, scene, as_started, dir, pr, "", start,
                                            run_context(as_started, scene), &st, name)
                                    : shear(w, scene, as_started, dir, pr, "", start,
                                            run_context(as_started, scene));
  if (!o.quiet && o.print_summary && res.code == kExitOk)
    std::printf("%s\n", res.summary.dump(2).c_str());
  return res.code;
}

} // namespace couette::app
