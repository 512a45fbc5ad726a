// The `couette` command: wires scene loading, the simulation core and (later) the renderer.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/study/campaign/campaign_command.hpp"
#include "app/study/converge/converge_command.hpp"
#include "app/run/couette_commands.hpp"
#if COUETTE_HAVE_GUI
#include "app/gui/gui.hpp"
#endif
#if COUETTE_HAVE_RENDER
#include "app/record/headless.hpp"
#endif
#include "app/run/interrupt.hpp"
#include "app/run/box_steps.hpp"
#include "app/run/steady_start.hpp"
#include "app/run/snapshot_fill.hpp"
#include "sim/atomic_file.hpp"
#include "app/run/vtk_output.hpp"
#include "sim/checkpoint.hpp"
#include "sim/annulus.hpp"
#include "sim/builders.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

#if !COUETTE_HAVE_RENDER
// The core-only build (COUETTE_BUILD_RENDER=OFF) has no recorder: record_options refuses
// --frames and --movie before anything runs, so these names only keep run_command one function.
namespace couette {
struct RecordOptions {
  bool frames = false;
};
struct AsyncRecorder {
  explicit AsyncRecorder(const RecordOptions&) {}
  void add(const Snapshot&) {}
  int finish() { return 0; }
  double busy_seconds() const { return 0; }
};
} // namespace couette
#endif

namespace fs = std::filesystem;
using couette::Scene;
using couette::SceneError;
using nlohmann::json;

namespace {

using couette::app::kExitBadInput;
using couette::app::kExitBlowUp;

// `couette run`: the options shared with the annular-cell commands, plus frames and movie.
struct RunOptions : couette::app::CouetteOptions {
  std::string cache; // couette: prepared-state cache folder (CLI11 binds a string)
  // frames and movie
  long long frames = 0; // draw every this many steps (PNG frames unless only --movie)
  std::string movie;
  std::string colouring = "velocity";
  std::string size = "1280x720";
  bool plots = false;
  bool inner_wall = false;
  long long vtk = 0; // ParaView files every this many steps (app/vtk_output.hpp)
};

#if !COUETTE_HAVE_RENDER
std::optional<couette::RecordOptions> record_options(const RunOptions& o, const fs::path&,
                                                     const std::string&) {
  if (o.frames > 0 || !o.movie.empty())
    throw SceneError(
        "--frames, --movie: this couette is built without rendering (configure with "
        "-DCOUETTE_BUILD_RENDER=ON)");
  return std::nullopt;
}
#else
// --size WIDTHxHEIGHT of `run` and `gui`.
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

// The frame options of `run`, checked before anything runs (exit 2 on a bad value).
std::optional<couette::RecordOptions> record_options(const RunOptions& o, const fs::path& out,
                                                     const std::string& title) {
  if (o.frames <= 0 && o.movie.empty()) return std::nullopt;
  if (o.frames < 0) throw SceneError("--frames: must be a positive number of steps");
  couette::RecordOptions r;
  r.out_dir = out;
  r.frames = o.frames > 0;
  r.movie = o.movie;
  parse_size(o.size, r.width, r.height);
  try {
    r.frame.draw.colouring = couette::colouring_from_string(o.colouring);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("--colouring: ") + e.what());
  }
  r.frame.plots = o.plots;
  r.frame.inner_wall_zoom = o.inner_wall;
  r.frame.title = title;
  return r;
}
#endif

std::uint64_t frame_interval(const RunOptions& o) {
  return o.frames > 0 ? static_cast<std::uint64_t>(o.frames) : 100;
}
// Frames and VTK files share one stream of snapshots, taken every gcd of their intervals.
std::uint64_t snapshot_interval(const RunOptions& o, bool drawing) {
  const auto vtk = static_cast<std::uint64_t>(std::max(0LL, o.vtk));
  if (!drawing) return vtk;
  return vtk ? std::gcd(frame_interval(o), vtk) : frame_interval(o);
}

couette::app::CouetteOptions couette_options(const RunOptions& o) {
  couette::app::CouetteOptions c = o;
  c.cache_dir = o.cache;
  return c;
}

std::uint64_t steps_for(const Scene& s, const couette::World& w, std::uint64_t fallback) {
  if (s.integer("run.steps") > 0) return static_cast<std::uint64_t>(s.integer("run.steps"));
  if (s.num("run.time") > 0)
    return static_cast<std::uint64_t>(std::ceil(s.num("run.time") / w.dt()));
  return fallback;
}

json base_summary(const Scene& s, const couette::World& w, double wall_seconds) {
  json j;
  j["scene"] = s.source;
  j["type"] = s.type();
  j["n_grains"] = w.grains().n_free;
  j["n_wall_grains"] = w.grains().size() - w.grains().n_free;
  j["steps"] = w.step_count();
  j["sim_time"] = w.time();
  j["dt"] = w.dt();
  j["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  j["integrator"] = couette::to_string(w.config().integrator);
  j["wall_seconds"] = wall_seconds;
  j["particle_steps_per_second"] =
      wall_seconds > 0 ? static_cast<double>(w.grains().n_free) * w.step_count() / wall_seconds
                       : 0.0;
  j["max_overlap"] = w.max_overlap_seen();
  j["neighbour_rebuilds"] = w.rebuilds();
  j["status"] = "ok";
  return j;
}

int run_command(const RunOptions& o) {
  Scene scene = couette::app::load_scene_with_overrides(o);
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
    couette::app::clear_stale_outputs(out, "");
  }
  const couette::OutputFolderGuard guard(out.string());
  const auto rec_opt =
      record_options(o, out,
                     scene.str("scene.name").empty() ? fs::path(o.scene_path).stem().string()
                                                     : scene.str("scene.name"));
  std::unique_ptr<couette::AsyncRecorder> rec;
  try {
    if (rec_opt) rec = std::make_unique<couette::AsyncRecorder>(*rec_opt);
  } catch (const SceneError&) { throw; } catch (const std::runtime_error& e) {
    // ffmpeg missing, an output folder that cannot be made, no OSMesa: nothing has run yet.
    throw couette::OutputError(e.what());
  }
  std::unique_ptr<couette::VtkSeries> vtk;
  if (o.vtk > 0) vtk = std::make_unique<couette::VtkSeries>(out);
  const std::uint64_t every = snapshot_interval(o, rec != nullptr);
  std::optional<std::uint64_t> first_step;
  // `end`: the last state of a box or collision run, kept by every output.
  auto on_snapshot = [&](const couette::Snapshot& s, bool end) {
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
    if (!rec) return;
    const int n = rec->finish();
    if (!o.quiet) {
      std::fprintf(stderr, "couette: %d frames", n);
      if (rec_opt->frames) std::fprintf(stderr, " in %s", (out / "frames").string().c_str());
      if (!o.movie.empty())
        std::fprintf(stderr, "%s%s", rec_opt->frames ? " and " : " in ", o.movie.c_str());
      std::fprintf(stderr, " (drawing took %.1f s on its own thread)\n", rec->busy_seconds());
    }
  };
  if (type == "couette") {
    auto c = couette_options(o);
    if (rec || vtk) {
      c.frame_every = every;
      c.on_frame = [&](const couette::Snapshot& s) { on_snapshot(s, false); };
    }
    const int code = couette::app::couette_run(c);
    finish_frames();
    return code;
  }
  couette::World world =
      type == "collision" ? couette::build_collision(scene) : couette::build_box(scene);
  couette::Snapshot snap;
  auto frame = [&](const couette::World& w, bool end) {
    couette::fill_snapshot(w, snap);
    snap.phase = "running";
    on_snapshot(snap, end);
  };
  // Steps `n` with a frame every frame_interval steps (and one of the start).
  auto run_with_frames = [&](couette::World& w, std::uint64_t n) {
    frame(w, n == 0);
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(every, n - done);
      w.run(k);
      done += k;
      frame(w, done == n);
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  json extra;
  int code = 0;
  try {
    if (type == "collision") {
      const auto c = couette::collision_spec(scene);
      const std::uint64_t cap = scene.integer("run.steps") > 0
                                    ? static_cast<std::uint64_t>(scene.integer("run.steps"))
                                    : 0;
      // With frames, the collision is replayed: run_collision decides how many steps it takes
      // (until the grains separate), then a copy of the start takes them with frames. The
      // dynamics is deterministic, so the frames show the run that is measured.
      const couette::World start = world;
      const auto res = couette::run_collision(world, cap);
      if (rec || vtk) {
        couette::World replay = start;
        run_with_frames(replay, res.steps);
      }
      extra["restitution"] = res.restitution;
      extra["contact_duration"] = res.contact_duration;
      extra["contact_duration_over_tc"] = res.contact_duration / world.smallest_contact_time();
      extra["expected_restitution_clipped"] = couette::clipped_restitution(scene.num("material.e"));
      extra["separated"] = res.separated;
      if (c.angle_deg > 0 || c.spin != 0) {
        extra["tangential_restitution"] = res.tangential_restitution;
        extra["rebound_spin"] = res.rebound_spin;
        extra["max_ft_over_mu_fn"] = res.max_ft_over_mu_fn;
      }
    } else {
      const std::uint64_t n = steps_for(scene, world, 1000);
      const double e0 = world.kinetic_energy() + world.elastic_energy();
      if (rec || vtk) run_with_frames(world, n);
      else couette::app::run_box_steps(world, scene, n, out, o.quiet);
      extra["energy_initial"] = e0;
      extra["energy_final"] = world.kinetic_energy() + world.elastic_energy();
      extra["contacts"] = world.contact_count();
    }
  } catch (const couette::app::Interrupted& e) {
    json j = base_summary(scene, world, seconds());
    j["status"] = "interrupted";
    j["signal"] = e.signal;
    j["checkpoint"] = (out / "checkpoint.ckpt").string();
    couette::app::write_json(out / "summary.json", j);
    std::fprintf(stderr, "couette: %s at step %llu; state saved in %s\n", e.what(),
                 static_cast<unsigned long long>(world.step_count()),
                 (out / "checkpoint.ckpt").c_str());
    finish_frames();
    return e.exit_code();
  } catch (const couette::BlowUp& b) {
    std::fprintf(stderr, "couette: %s\n", b.what());
    extra["blow_up"] = {{"step", b.step}, {"grain", b.grain}, {"value", b.value}};
    if (fs::exists(out / "last_good.ckpt"))
      extra["blow_up"]["last_good_checkpoint"] = (out / "last_good.ckpt").string();
    code = kExitBlowUp;
    json j = base_summary(scene, world, seconds());
    j["status"] = b.what();
    j.update(extra);
    couette::app::write_json(out / "summary.json", j);
    finish_frames();
    return code;
  }
  json j = base_summary(scene, world, seconds());
  j.update(extra);
  couette::app::write_json(out / "summary.json", j);
  finish_frames();
  if (!o.quiet && o.print_summary) std::printf("%s", j.dump(2).append("\n").c_str());
  return code;
}

// --resume DIR: everything the run needs is in DIR's checkpoint; options that would change it
// are refused rather than ignored.
int resume_command(const couette::app::CouetteOptions& o) {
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
  return couette::app::couette_resume(o);
}

int resume_command(const RunOptions& o) {
  if (o.frames > 0 || !o.movie.empty())
    throw SceneError(
        "--resume: --frames and --movie cannot be given (a resumed run draws no frames)");
  if (!o.cache.empty())
    throw SceneError(
        "--resume: --cache cannot be given (the run keeps the cache it was started with)");
  return resume_command(static_cast<const couette::app::CouetteOptions&>(o));
}

#ifndef COUETTE_SOURCE_DIR
#define COUETTE_SOURCE_DIR "."
#endif

#ifndef COUETTE_INSTALL_DATA_REL
#define COUETTE_INSTALL_DATA_REL "share/couette"
#endif

// The default scene: under the working directory first (a checkout), then beside an installed
// binary (PREFIX/bin/couette finds PREFIX/share/couette/assets/, wherever PREFIX was moved),
// then under the source tree this binary was built from (baked in at build time), so
// `./build/app/couette` works from anywhere.
fs::path find_default_scene() {
  const fs::path rel = fs::path("assets") / "scenes" / "couette_R25.toml";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> bases{fs::current_path()};
  if (!ec) bases.push_back(exe.parent_path().parent_path() / COUETTE_INSTALL_DATA_REL);
  bases.push_back(COUETTE_SOURCE_DIR);
  for (const fs::path& base : bases)
    if (fs::exists(base / rel, ec)) return base / rel;
  throw SceneError(
      "cannot find " + rel.string() +
      " under the working directory, beside the installed binary or under " COUETTE_SOURCE_DIR);
}

#if COUETTE_HAVE_RENDER
// The steady state the demo starts from: the shipped one when it matches the scene, else the
// one rebuilt into the cache, else rebuilt now (preparation through the cache, then the
// transient of the SPEC), with a message saying why.
fs::path steady_start_for_demo(const std::string& scene_path, const Scene& scene,
                               const fs::path& cache) {
  namespace app = couette::app;
  std::string note;
  if (auto st =
          app::find_steady(scene, app::shipped_steady_path(scene_path, scene), cache, &note)) {
    std::fprintf(stderr, "couette: %s (wall travel %.0f at V_theta = %g)\n", note.c_str(),
                 st->travel, scene.num("drive.V_theta"));
    return st->file;
  }
  std::fprintf(stderr,
               "couette: %s; rebuilding the steady state through the cache (the transient of %g "
               "wall travels)\n",
               note.c_str(), scene.num("steady.transient_travel"));
  app::CouetteOptions c;
  c.scene_path = scene_path;
  c.sets = {"steady.measure_travel=1", "steady.samples=1"}; // the transient is what is wanted
  c.until_steady = true;
  c.cache_dir = cache;
  c.out = (cache / "steady-rebuild").string();
  c.print_summary = false;
  if (const int code = app::couette_run(c); code != 0)
    throw std::runtime_error("rebuilding the steady state failed (exit " + std::to_string(code) +
                             ")");
  const fs::path dst = app::steady_cache_path(scene, cache);
  fs::create_directories(dst.parent_path());
  fs::copy_file(fs::path(c.out) / "final.ckpt", dst, fs::copy_options::overwrite_existing);
  std::fprintf(stderr, "couette: steady state saved to %s\n", dst.string().c_str());
  return dst;
}

// The headless demo: prepare (or load the cache), shear a few wall travels, frames + movie with
// the plots beside the grains, profiles and summary in out/.
int headless_demo(const std::string& scene_path, const std::vector<std::string>& sets,
                  const std::string& out_dir) {
  RunOptions ro;
  ro.scene_path = scene_path;
  ro.sets = sets;
  ro.out = out_dir;
  ro.cache = (fs::path(out_dir) / "cache").string();
  ro.plots = true;
  ro.print_summary = false; // a few lines below instead of the whole summary.json
  const fs::path out(out_dir);
  Scene scene = couette::app::load_scene_with_overrides(ro);
  try {
    couette::find_ffmpeg();
    ro.movie = (out / "movie.mp4").string();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: %s: writing PNG frames only\n", e.what());
  }
  constexpr int kFrames = 300; // 10 s of movie at 30 fps
  if (scene.type() == "couette") {
    // From a steady state (shipped, or rebuilt into the cache), a wall travel of 60: the
    // profiles average 200 samples of a steady state and settle on their reference lines.
    // About a minute on two cores for R25, most of it drawing.
    ro.from = steady_start_for_demo(scene_path, scene, fs::path(ro.cache)).string();
    const double travel = 60;
    const couette::World w = couette::build_annulus(scene);
    const double V = scene.num("drive.V_theta") > 0 ? scene.num("drive.V_theta") : 1.0;
    const auto steps = static_cast<long long>(std::ceil(travel / (V * w.dt())));
    ro.steps = steps;
    ro.frames = std::max(1LL, steps / kFrames);
  } else {
    const couette::World w =
        scene.type() == "collision" ? couette::build_collision(scene) : couette::build_box(scene);
    const long long steps = static_cast<long long>(steps_for(scene, w, 3000));
    ro.steps = steps;
    ro.frames = std::max(1LL, steps / kFrames);
  }
  std::fprintf(stderr, "couette: headless run of %s: frames every %lld steps into %s\n",
               scene_path.c_str(), ro.frames, (out / "frames").string().c_str());
  const int code = run_command(ro);
  if (code == 0) {
    try {
      std::ifstream in(out / "summary.json");
      const json j = json::parse(in);
      if (j.contains("S") && j["S"].is_number())
        std::printf(
            "couette: %s sheared over a wall travel of %.1f: S = %.3f P (inner-wall torque), R_o = "
            "%.2f, %.3g particle-steps/s with drawing; averages %s (wall travel %.0f since the "
            "last change)\n",
            fs::path(scene_path).stem().c_str(), j.value("wall_travel", 0.0), j["S"].get<double>(),
            j.value("R_o_mean", 0.0), j.value("particle_steps_per_second", 0.0),
            j.value("steady", false) ? "steady" : "NOT steady",
            j.value("wall_travel_since_change", 0.0));
    } catch (const std::exception&) {
      // The summary is a nicety here; the files list below is what matters.
    }
    std::printf("couette: wrote\n  %s/frame_*.png\n", (out / "frames").string().c_str());
    if (!ro.movie.empty()) std::printf("  %s\n", ro.movie.c_str());
    for (const char* f : {"profiles.csv", "profiles_fine.csv", "summary.json"})
      if (fs::exists(out / f)) std::printf("  %s\n", (out / f).string().c_str());
    std::printf("a live window: ./build/app/couette gui (with a display)\n");
  }
  return code;
}
#endif

} // namespace

int main(int argc, char** argv) {
#if COUETTE_HAVE_RENDER
  couette::share_cores_with_software_gl(); // before GLFW or OSMesa load Mesa
  couette::app::set_layer_map_painter(couette::write_layer_map_png);
#endif
  CLI::App app{"couette: 2D DEM of dense granular shear in an annular Couette cell"};
  app.require_subcommand(0, 1);
  std::string default_scene;
  try {
    default_scene = find_default_scene().string();
  } catch (const SceneError&) { default_scene = "assets/scenes/couette_R25.toml, not found here"; }
  app.footer("With no command: the default scene (" + default_scene +
             ") in a window where a display exists,\n"
             "else offscreen: frames, movie, profiles and summary in out/ (prepared state cached "
             "in out/cache/).");
  RunOptions ro;
  auto* run = app.add_subcommand("run", "run a scene and write DIR/summary.json");
  run->add_option("scene", ro.scene_path, "scene file (TOML); not with --resume");
  run->add_option("--set", ro.sets, "override a scene key: section.key=value (repeatable)");
  run->add_option("--out", ro.out, "output folder (default: the scene's output.dir)");
  auto* steps_opt = run->add_option("--steps", ro.steps, "number of steps");
  auto* time_opt = run->add_option("--time", ro.time, "simulated time")->excludes(steps_opt);
  run->add_flag("--quiet", ro.quiet, "print nothing but errors");
  run->add_option("--from", ro.from,
                  "couette: start from this checkpoint (default: prepare first)");
  run->add_option("--resume", ro.resume,
                  "couette: continue the interrupted run in this output folder from its "
                  "checkpoint.ckpt (bit for bit as if never stopped)");
  run->add_flag(
      "--until-steady", ro.until_steady,
      "couette: transient (wall travel steady.transient_travel) then measurement (steady.samples "
      "samples over steady.measure_travel); the default when neither --steps nor --time is given");
  auto* keys = app.add_subcommand("keys", "list every scene key with its default and meaning");
  run->add_option("--cache", ro.cache,
                  "couette: prepared-state cache folder (load the preparation from there if it "
                  "matches, else store it there)");
  run->add_option("--frames", ro.frames,
                  "draw a frame every EVERY steps (offscreen) into DIR/frames/frame_000000.png ...")
      ->check(CLI::Validator(
          [](std::string& v) {
            return std::atoll(v.c_str()) > 0 ? std::string()
                                             : "must be a positive number of steps (got " + v + ")";
          },
          "STEPS"));
  run->add_option(
      "--movie", ro.movie,
      "stream the frames to ffmpeg into this .mp4 (alone: a frame every 100 steps, no PNGs)");
  run->add_option("--colouring", ro.colouring,
                  "velocity, forces, mobilisation, spin, order (|psi_6| of contact neighbours) or "
                  "layer (default velocity)");
  run->add_option("--size", ro.size, "frame size WIDTHxHEIGHT (default 1280x720)");
  run->add_flag("--plots", ro.plots, "compose the radial-profile plots next to the grains");
  run->add_flag("--inner-wall", ro.inner_wall,
                "frame the first layers at the inner wall instead of the whole cell");
  run->add_option(
         "--vtk", ro.vtk,
         "ParaView files every EVERY steps: DIR/couette.pvd, DIR/vtk/*.vtp, DIR/profiles.vtp")
      ->check(CLI::PositiveNumber);
  run->add_flag("--layer-map", ro.layer_map,
                "couette: DIR/layer_map.csv and .png, the density of grain centres over the first "
                "8 d in the frame of the inner wall, averaged over the measurement");

#if COUETTE_HAVE_GUI
  couette::GuiOptions go;
  bool gui_headless = false;
  std::string gui_colouring = "velocity";
  auto* gui = app.add_subcommand(
      "gui", "show a scene live in a window (the default command, with the default scene)");
  gui->add_option("scene", go.scene_path,
                  "scene file (TOML); default assets/scenes/couette_R25.toml");
  gui->add_option("--set", go.sets, "override a scene key: section.key=value (repeatable)");
  gui->add_option("--screenshot", go.screenshot, "write a PNG of the window after the last frame");
  gui->add_option("--exit-after", go.exit_after,
                  "run this many frames (of the shear, for a couette scene), then exit");
  gui->add_option("--out", go.out_dir,
                  "folder for screenshots, movies and checkpoints saved from the UI (default out)");
  gui->add_option("--cache", go.cache_dir, "prepared-state cache folder (default out/cache)");
  gui->add_option("--max-fps", go.max_fps, "frames per second at most (default 60; 0: no limit)");
  gui->add_option("--steps-per-frame", go.steps_per_frame,
                  "simulation steps per drawn frame (default 0: as fast as it goes)");
  gui->add_option("--colouring", gui_colouring,
                  "velocity, forces, mobilisation, spin, order or layer");
  gui->add_option("--pin", go.pin,
                  "inspect the grain of this id from the start (a click on a grain does the same)");
  gui->add_flag("--trails", go.trails,
                "draw the first three layers' trails in the inner wall's frame (key T)");
  gui->add_flag("--layer-map", go.layer_map, "open the layer map window (key L)");
  gui->add_flag("--inner-wall", go.inner_wall,
                "frame the first layers at the inner wall instead of the whole cell (key I)");
  gui->add_option("--status-json", go.status_json,
                  "write what the window shows to this JSON file every frame (for tests)");
  std::string gui_size;
  gui->add_option("--size", gui_size, "window size WIDTHxHEIGHT (default 1600x900)");
  gui->add_flag("--classroom", go.classroom,
                "large letters, the whole ring in velocity colours, three plots, status in words");
  gui->add_flag("--headless", gui_headless,
                "no window: the headless run of the scene (frames, movie, profiles in --out)");
#else
  // Built without the window: the command still exists so that it can say so (exit 2).
  auto* gui = app.add_subcommand("gui", "not built here (configure with -DCOUETTE_BUILD_GUI=ON)");
  gui->allow_extras();
#endif
  bool top_headless = false;
  app.add_flag("--headless", top_headless,
               "with no command: run the default scene offscreen even where a display exists");

  couette::app::CouetteOptions po;
  auto* prep =
      app.add_subcommand("prepare",
                         "couette: deposit and compress frictionless grains to equilibrium at P; "
                         "writes DIR/prepared.ckpt and DIR/summary.json");
  prep->add_option("scene", po.scene_path, "couette scene file (TOML); not with --resume");
  prep->add_option(
      "--resume", po.resume,
      "continue the interrupted preparation in this output folder from its checkpoint.ckpt");
  prep->add_option("--set", po.sets, "override a scene key: section.key=value (repeatable)");
  prep->add_option("--out", po.out, "output folder (default: the scene's output.dir)");
  prep->add_flag("--quiet", po.quiet, "print nothing but errors");

  couette::app::CouetteOptions so;
  std::string v_list;
  auto* sweep = app.add_subcommand("sweep",
                                   "couette: steady states for decreasing V_theta, each from the "
                                   "previous one; DIR/V_<v>/ per value and DIR/sweep.csv");
  sweep->add_option("scene", so.scene_path, "couette scene file (TOML)")->required();
  sweep
      ->add_option("--V", v_list,
                   "comma-separated V_theta values, e.g. 2.5,1.0,0.25 (run from the highest down)")
      ->required();
  sweep->add_option("--set", so.sets, "override a scene key: section.key=value (repeatable)");
  sweep->add_option("--out", so.out, "output folder (default: the scene's output.dir)");
  sweep->add_option("--from", so.from, "start from this checkpoint (default: prepare first)");
  sweep->add_flag("--quiet", so.quiet, "print nothing but errors");

  couette::app::ConvergeOptions cvo;
  auto* conv = app.add_subcommand("converge",
                                  "speed against error: every combination of the --vary lists from "
                                  "one start; DIR/converge.{csv,json,png}");
  conv->add_option("scene", cvo.scene_path, "collision or couette scene file (TOML)")->required();
  conv->add_option("--from", cvo.from, "couette: the checkpoint every variant starts from");
  conv->add_option("--vary", cvo.vary,
                   "section.key=a,b,c (repeatable; the cross product runs), e.g. "
                   "run.dt_over_tc=0.01,0.02,0.04")
      ->required();
  conv->add_option("--set", cvo.sets,
                   "override a scene key for every variant: section.key=value (repeatable)");
  conv->add_option("--out", cvo.out, "output folder (default: the scene's output.dir/converge)");
  conv->add_option("--batches", cvo.batches,
                   "couette: batches of the measurement for the scatter (default 4)");
  conv->add_flag("--quiet", cvo.quiet, "print nothing but errors");
  std::string replot_json, replot_png;
  auto* replot =
      app.add_subcommand("converge-replot",
                         "draw a converge.png again from its converge.json, the defaults marked "
                         "as they are now");
  replot->add_option("json", replot_json, "converge.json of a converge run")->required();
  replot->add_option("--out", replot_png, "the picture to write (PNG)")->required();

  std::string cmp_a, cmp_b;
  auto* cmp = app.add_subcommand(
      "compare-sectors",
      "couette: Appendix A error indicator epsilon between runs at Theta and 2 Theta");
  cmp->add_option("A", cmp_a, "run folder (summary.json, profiles.csv)")->required();
  cmp->add_option("B", cmp_b, "run folder at the other sector")->required();

  couette::app::CampaignOptions co;
  auto* camp = app.add_subcommand("campaign",
                                  "couette: every chain of a campaign file (scenes x wall speeds), "
                                  "resumable, here or on Slurm; DIR/report/ at the end");
  camp->add_option("file", co.file, "campaign file (TOML), e.g. assets/campaigns/quick.toml")
      ->required();
  camp->add_option("--out", co.out, "output folder (default: the campaign's campaign.out)");
  camp->add_option("--jobs", co.jobs, "runs at once on this machine (default: the cores available)")
      ->check(CLI::PositiveNumber);
  camp->add_flag("--status", co.status,
                 "print the state of every run (whichever mode ran it) and exit");
  camp->add_flag("--report", co.report, "(re)write DIR/report/ from the runs done so far and exit");
  camp->add_flag(
      "--slurm", co.slurm,
      "submit one Slurm job per run, chained with --dependency=afterok, instead of running here");
  camp->add_flag("--dry-run", co.dry_run,
                 "with --slurm: write the job scripts and print the sbatch commands only");
  camp->add_option("--partition", co.partition,
                   "with --slurm: partition (default: the campaign's slurm.partition)");
  camp->add_option("--time", co.time,
                   "with --slurm: time limit of each job, HH:MM:SS (default: slurm.time)");
  camp->add_option("--sbatch", co.sbatch,
                   "with --slurm: a further sbatch option for every job, e.g. --sbatch=--account=X "
                   "(repeatable)");
  camp->add_option("--one", co.one,
                   "run only CHAIN/V_x (what each local child and each Slurm job executes)");
  camp->add_flag("--quiet", co.quiet, "print nothing but errors");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) { return app.exit(e) == 0 ? 0 : kExitBadInput; }
  if (*run || *prep || *sweep) couette::app::install_interrupt_handlers();
  try {
    if ((*run && ro.resume.empty() && ro.scene_path.empty()) ||
        (*prep && po.resume.empty() && po.scene_path.empty()))
      throw SceneError("scene: a scene file is required (or --resume DIR)");
    if (steps_opt->count() && ro.steps < 0)
      throw SceneError("--steps: must be >= 0 (got " + std::to_string(ro.steps) + ")");
    if (time_opt->count() && !(ro.time >= 0 && std::isfinite(ro.time)))
      throw SceneError("--time: must be a finite time >= 0 (got " + std::to_string(ro.time) + ")");
    if (*run) return ro.resume.empty() ? run_command(ro) : resume_command(ro);
    if (*prep) return po.resume.empty() ? couette::app::couette_prepare(po) : resume_command(po);
    if (*sweep) {
      std::stringstream ss(v_list);
      std::string item;
      while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (item.empty() || end != item.c_str() + item.size())
          throw SceneError("--V: not a number: '" + item + "'");
        so.V.push_back(v);
      }
      return couette::app::couette_sweep(so);
    }
    if (*cmp) return couette::app::couette_compare_sectors(cmp_a, cmp_b);
    if (*camp) return couette::app::couette_campaign(co);
    if (*conv) return couette::app::couette_converge(cvo);
    if (*replot) return couette::app::couette_converge_replot(replot_json, replot_png);
#if COUETTE_HAVE_GUI
    if (*gui) {
      if (go.scene_path.empty()) go.scene_path = find_default_scene().string();
      try {
        go.colouring = couette::colouring_from_string(gui_colouring);
      } catch (const std::runtime_error& e) {
        throw SceneError(std::string("--colouring: ") + e.what());
      }
      if (!gui_size.empty()) parse_size(gui_size, go.width, go.height);
      if (gui_headless) return headless_demo(go.scene_path, go.sets, go.out_dir.string());
      if (go.scenes_dir == "assets/scenes" && !fs::exists(go.scenes_dir))
        go.scenes_dir =
            fs::path(go.scene_path).parent_path(); // the picker offers the shipped scenes
      const int code = couette::run_gui(go);
      return code == couette::kExitNoWindow ? kExitBadInput : code;
    }
#else
    if (*gui)
      throw SceneError(
          "gui: this couette is built without the window (configure with -DCOUETTE_BUILD_GUI=ON)");
#endif
    if (*keys) {
      std::printf("%s", couette::describe_schema().c_str());
      return 0;
    }
    // No command: the default scene, in a window where one can be opened, else headless.
#if !COUETTE_HAVE_RENDER
    (void)top_headless;
    throw SceneError(
        "no command: the default demo draws frames, and this couette is built without rendering; "
        "see couette --help for prepare, run, sweep");
#else
    const fs::path scene = find_default_scene();
#if COUETTE_HAVE_GUI
    if (!top_headless && couette::display_available()) {
      couette::GuiOptions d;
      d.scene_path = scene.string();
      d.scenes_dir = scene.parent_path();
      const int code = couette::run_gui(d);
      if (code != couette::kExitNoWindow) return code;
      std::fprintf(stderr, "couette: no window; running headless instead\n");
    }
#else
    (void)top_headless;
#endif
    return headless_demo(scene.string(), {}, "out");
#endif
  } catch (const couette::CheckpointError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return kExitBadInput;
  } catch (const couette::OutputError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return kExitBadInput;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "couette: %s: %s\n", e.path1().c_str(), e.code().message().c_str());
    return kExitBadInput;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: error: %s\n", e.what());
    return 1;
  }
}
