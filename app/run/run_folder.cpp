#include "app/run/couette_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;

namespace couette::app {

void clear_stale_outputs(const fs::path& out, const std::string& keep) {
  std::error_code ec;
  const fs::path kept = keep.empty() ? fs::path() : fs::weakly_canonical(keep, ec);
  for (const char* f :
       {"summary.json", "final.ckpt", "checkpoint.ckpt", "last_good.ckpt", "prepared.ckpt",
        "profiles.csv", "profiles_fine.csv", "law.csv", "reference.csv", "sweep.csv", "energy.csv",
        "layer_map.csv", "layer_map.png", "couette.pvd", "profiles.vtp", "movie.mp4"}) {
    const fs::path p = out / f;
    if (!kept.empty() && fs::weakly_canonical(p, ec) == kept) continue;
    fs::remove(p, ec);
  }
}

void check_output_folder(const fs::path& out, bool force, const std::string& from) {
  std::error_code ec;
  if (force || !fs::is_directory(out, ec)) return;
  if (!from.empty() &&
      fs::weakly_canonical(fs::path(from).parent_path(), ec) == fs::weakly_canonical(out, ec))
    return;
  if (fs::exists(out / "checkpoint.ckpt", ec))
    throw SceneError(out.string() +
                     ": holds an interrupted run (checkpoint.ckpt; continue it with --resume " +
                     out.string() + "); --force replaces it, or choose another --out");
  std::string held;
  // A run killed before it wrote a summary or a periodic checkpoint left nothing to keep: the
  // same command again starts it over (tests/test_faults.cpp, kill -9).
  for (const char* f : {"summary.json", "final.ckpt"})
    if (fs::exists(out / f, ec)) held += std::string(held.empty() ? "" : ", ") + f;
  if (!held.empty())
    throw SceneError(out.string() + ": holds the results of another run (" + held +
                     "); --force replaces them, or choose another --out");
}

namespace {

void check_compatible(const Scene& scene, const Checkpoint& ck, const std::string& path) {
  // The geometry and the material live in the checkpoint's state; a scene asking for others
  // cannot be honoured by continuing from it. The integrator, the time step and the skin can:
  // continue_from_checkpoint switches them (CheckpointIO::change_stepping).
  for (const char* k :
       {"cell.n", "cell.Ri", "cell.sector", "grains.d_min", "grains.d_max", "material.kappa",
        "material.e", "material.kt_over_kn", "run.max_overlap", "run.sort_every"}) {
    if (scene.values.at(k) != ck.scene.values.at(k)) {
      std::ostringstream os;
      os << scene.source << ": " << k << " differs from the checkpoint " << path
         << "'s value; a run from a checkpoint keeps its geometry, material stiffness and "
            "neighbour settings";
      throw SceneError(os.str());
    }
  }
}

} // namespace

World continue_from_checkpoint(const Scene& scene, const std::string& path, Checkpoint* info) {
  Checkpoint ck;
  World w = CheckpointIO::load(path, &ck);
  if (info) *info = ck;
  check_compatible(scene, ck, path);
  if (!w.walls().present) throw SceneError(path + ": checkpoint holds no annular cell");
  // An adaptive skin continues from the checkpoint's (the skin of its last list, often one
  // chosen by a shear); a fixed one is the scene's.
  CheckpointIO::change_stepping(
      w, scene.integrator(), scene.num("run.dt_over_tc"),
      scene.flag("run.adapt_skin") ? w.config().skin : scene.num("run.skin"));
  w.set_threads(static_cast<int>(scene.integer("run.threads"))); // a speed, not part of the state
  return w;
}

std::uint64_t steps_for(const Scene& s, const World& w, std::uint64_t fallback) {
  if (s.integer("run.steps") > 0) return static_cast<std::uint64_t>(s.integer("run.steps"));
  if (s.num("run.time") > 0)
    return static_cast<std::uint64_t>(std::ceil(s.num("run.time") / w.dt()));
  return fallback;
}

Scene load_scene_with_overrides(const CouetteOptions& o) {
  Scene s = o.scene_path.empty() ? default_scene() : load_scene(o.scene_path);
  s.set_all(o.sets);
  // A range error names the option, not the scene file (issue 20).
  if (o.steps >= 0) s.set_value("run.steps", static_cast<long long>(o.steps), "--steps");
  if (o.time >= 0) {
    // run.steps wins over run.time: a --time given over a scene's run.steps would be ignored
    // (issue 20). --steps with --time is refused where they are parsed.
    if (o.steps < 0) s.set_value("run.steps", 0LL, "--time");
    s.set_value("run.time", o.time, "--time");
  }
  return s;
}

Scene load_couette_scene(const CouetteOptions& o) {
  Scene s = load_scene_with_overrides(o);
  if (s.type() != "couette")
    throw SceneError(s.source + ": scene.type: this command needs a \"couette\" scene (got \"" +
                     s.type() + "\")");
  return s;
}

} // namespace couette::app
