// `couette run`: a scene of any type, with frames, movie and VTK files where asked for; the
// steps themselves are app/run/'s (couette_run for the cell, box_run for a box or collision).
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <optional>

#include "app/cli/commands.hpp"
#include "app/cli/drawing.hpp"
#include "app/run/box_run.hpp"
#include "app/run/interrupt.hpp"
#include "app/run/vtk_output.hpp"
#include "sim/atomic_file.hpp"
#include "sim/input_file.hpp"

namespace fs = std::filesystem;

namespace couette::app {

namespace {

std::uint64_t frame_interval(const RunOptions& o) {
  return o.frames > 0 ? static_cast<std::uint64_t>(o.frames) : 100;
}
// Frames and VTK files share one stream of snapshots, taken every gcd of their intervals.
std::uint64_t snapshot_interval(const RunOptions& o, bool drawing) {
  const auto vtk = static_cast<std::uint64_t>(std::max(0LL, o.vtk));
  if (!drawing) return vtk;
  return vtk ? std::gcd(frame_interval(o), vtk) : frame_interval(o);
}

CouetteOptions couette_options(const RunOptions& o) {
  CouetteOptions c = o;
  c.cache_dir = o.cache;
  return c;
}

} // namespace

int run_command(const RunOptions& o) {
  Scene scene = load_scene_with_overrides(o);
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  const std::string type = scene.type();
  // The recorder exists before the run starts: a missing ffmpeg or OSMesa stops it here.
  if (type != "couette") {
    // These belong to the annular-cell protocol; silently ignoring them would run something else.
    if (!o.from.empty())
      throw SceneError(
          "--from: only a couette scene starts from a checkpoint (this scene is of type \"" + type +
          "\")");
    if (o.until_steady)
      throw SceneError(
          "--until-steady: only a couette scene has a steady state (this scene is of type \"" +
          type + "\")");
    if (!o.cache.empty())
      throw SceneError(
          "--cache: only a couette scene has a prepared state to cache (this scene is of type \"" +
          type + "\")");
  } else if (!o.cache.empty() && fs::exists(o.cache)) {
    // A file given as the cache would be found only when the preparation is stored, at its end.
    if (const std::string why = not_a_folder(o.cache, "cache folder"); !why.empty())
      throw SceneError("--cache: " + why);
  }
  if (type == "couette" && !o.from.empty()) {
    (void)CheckpointIO::load(o.from); // a bad --from is named before the folder is looked at
  }
  // Locked before its files are looked at: a second command into the folder of a running one is
  // refused at once, the first's files untouched (the commands below lock it again, harmlessly).
  const OutputFolderGuard guard(out.string());
  check_output_folder(out, o.force, o.from);
  clear_stale_outputs(out, o.from);
  // The frames and ParaView series of a run that drew them: a rerun without --frames or --vtk
  // would leave them beside its own summary (issue 20). Before the recorder makes them anew.
  std::error_code ec;
  for (const char* d : {"vtk", "frames"}) fs::remove_all(out / d, ec);
  const std::unique_ptr<FrameRecorder> rec =
      make_frame_recorder(o, out,
                          scene.str("scene.name").empty() ? fs::path(o.scene_path).stem().string()
                                                          : scene.str("scene.name"));
  std::unique_ptr<VtkSeries> vtk;
  if (o.vtk > 0) vtk = std::make_unique<VtkSeries>(out);
  const std::uint64_t every = snapshot_interval(o, rec != nullptr);
  std::optional<std::uint64_t> first_step;
  // `end`: the last state of a box or collision run, kept by every output.
  auto on_snapshot = [&](const Snapshot& s, bool end) {
    if (!first_step) first_step = s.step;
    const std::uint64_t k = s.step - *first_step;
    if (rec && (end || k % frame_interval(o) == 0)) rec->add(s);
    if (vtk && (end || k % static_cast<std::uint64_t>(o.vtk) == 0)) vtk->add(s);
  };
  auto finish_frames = [&] {
    if (vtk) {
      const int profiles = vtk->write_profiles();
      if (!o.quiet)
        std::fprintf(stderr, "couette: %d VTK frames in %s%s\n", vtk->frames(),
                     (out / "couette.pvd").string().c_str(),
                     profiles ? " and the profiles in profiles.vtp" : "");
    }
    if (rec) rec->finish(o.quiet);
  };
  if (type == "couette") {
    auto c = couette_options(o);
    if (rec || vtk) {
      c.frame_every = every;
      c.on_frame = [&](const Snapshot& s) { on_snapshot(s, false); };
    }
    const int code = couette_run(c);
    finish_frames();
    return code;
  }
  BoxFrames frames;
  if (rec || vtk) {
    frames.every = every;
    frames.on_frame = on_snapshot;
  }
  frames.finish = finish_frames;
  return box_run(scene, out, o, frames);
}

Command add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "run a scene and write DIR/summary.json");
  run->add_option("scene", options->scene_path, "scene file (TOML); not with --resume");
  run->add_option("--set", options->sets, "override a scene key: section.key=value (repeatable)");
  add_out_option(run, options->out, "output folder (default: the scene's output.dir)");
  add_force_flag(run, options->force);
  auto* steps_opt = run->add_option("--steps", options->steps, "number of steps")
                        ->transform(whole_number<long long>());
  auto* time_opt = run->add_option("--time", options->time, "simulated time")
                       ->check(finite_number())
                       ->excludes(steps_opt);
  run->add_flag("--quiet", options->quiet, "print nothing but errors");
  run->add_option("--from", options->from,
                  "couette: start from this checkpoint (default: prepare first)");
  run->add_option("--resume", options->resume,
                  "couette: continue the interrupted run in this output folder from its "
                  "checkpoint.ckpt (bit for bit as if never stopped)");
  run->add_flag(
      "--until-steady", options->until_steady,
      "couette: transient (wall travel steady.transient_travel) then measurement (steady.samples "
      "samples over steady.measure_travel); the default when neither --steps nor --time is given");
  run->add_option("--cache", options->cache,
                  "couette: prepared-state cache folder (load the preparation from there if it "
                  "matches, else store it there)");
  run->add_option("--frames", options->frames,
                  "draw a frame every EVERY steps (offscreen) into DIR/frames/frame_000000.png ...")
      ->transform(whole_number<long long>())
      ->check(positive_count("steps"));
  run->add_option(
      "--movie", options->movie,
      "stream the frames to ffmpeg into this .mp4 (alone: a frame every 100 steps, no PNGs)");
  run->add_option("--colouring", options->colouring,
                  "velocity, forces, mobilisation, spin, order (|psi_6| of contact neighbours) or "
                  "layer (default velocity)");
  run->add_option("--size", options->size, "frame size WIDTHxHEIGHT (default 1280x720)");
  run->add_flag("--plots", options->plots, "compose the radial-profile plots next to the grains");
  run->add_flag("--inner-wall", options->inner_wall,
                "frame the first layers at the inner wall instead of the whole cell");
  run->add_option(
         "--vtk", options->vtk,
         "ParaView files every EVERY steps: DIR/couette.pvd, DIR/vtk/*.vtp, DIR/profiles.vtp")
      ->transform(whole_number<long long>())
      ->check(positive_count("steps"));
  run->add_flag("--layer-map", options->layer_map,
                "couette: DIR/layer_map.csv and .png, the density of grain centres over the first "
                "8 d in the frame of the inner wall, averaged over the measurement");
  return {
      run, [options, steps_opt, time_opt] {
        install_interrupt_handlers();
        if (options->resume.empty() && options->scene_path.empty())
          throw SceneError("scene: a scene file is required (or --resume DIR)");
        // 0 would be run.steps = 0, the scene's default length: --steps 0 ignored.
        if (steps_opt->count() && options->steps < 1)
          throw SceneError("--steps: must be >= 1 (got " + std::to_string(options->steps) + ")");
        if (time_opt->count() && !(options->time >= 0 && std::isfinite(options->time)))
          throw SceneError("--time: must be a finite time >= 0 (got " +
                           std::to_string(options->time) + ")");
        options->resume_as = "run";
        return options->resume.empty() ? run_command(*options) : resume_command(*options);
      }};
}

} // namespace couette::app
