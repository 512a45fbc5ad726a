// The headless demo and the default command (no command given), built with render/.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/cli/drawing.hpp"
#include "app/run/box_run.hpp"
#include "app/run/interrupt.hpp"
#include "app/run/steady_start.hpp"
#include "render/image_io.hpp"
#include "sim/annulus.hpp"
#include "sim/builders.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

// The steady state the demo starts from: the shipped one when it matches the scene, else the
// one rebuilt into the cache, else rebuilt now (preparation through the cache, then the
// transient of the SPEC), with a message saying why.
fs::path steady_start_for_demo(const std::string& scene_path, const Scene& scene,
                               const fs::path& cache) {
  std::string note;
  if (auto st = find_steady(scene, shipped_steady_path(scene_path, scene), cache, &note)) {
    std::fprintf(stderr, "couette: %s (wall travel %.0f at V_theta = %g)\n", note.c_str(),
                 st->travel, scene.num("drive.V_theta"));
    return st->file;
  }
  std::fprintf(stderr,
               "couette: %s; rebuilding the steady state through the cache (the transient of %g "
               "wall travels)\n",
               note.c_str(), scene.num("steady.transient_travel"));
  CouetteOptions c;
  c.scene_path = scene_path;
  c.sets = {"steady.measure_travel=1", "steady.samples=1"}; // the transient is what is wanted
  c.until_steady = true;
  c.cache_dir = cache;
  c.out = (cache / "steady-rebuild").string();
  c.print_summary = false;
  if (const int code = couette_run(c); code != 0)
    throw std::runtime_error("rebuilding the steady state failed (exit " + std::to_string(code) +
                             ")");
  const fs::path dst = steady_cache_path(scene, cache);
  fs::create_directories(dst.parent_path());
  fs::copy_file(fs::path(c.out) / "final.ckpt", dst, fs::copy_options::overwrite_existing);
  std::fprintf(stderr, "couette: steady state saved to %s\n", dst.string().c_str());
  return dst;
}

// What the demo made, on stdout.
void print_demo_outputs(const std::string& scene_path, const RunOptions& run, const fs::path& out) {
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
  if (!run.movie.empty()) std::printf("  %s\n", run.movie.c_str());
  for (const char* f : {"profiles.csv", "profiles_fine.csv", "summary.json"})
    if (fs::exists(out / f)) std::printf("  %s\n", (out / f).string().c_str());
  std::printf("a live window: ./build/app/couette gui (with a display)\n");
}

} // namespace

int headless_demo(const std::string& scene_path, const std::vector<std::string>& sets,
                  const std::string& out_dir, bool replace) {
  RunOptions run;
  run.scene_path = scene_path;
  run.sets = sets;
  run.out = out_dir;
  // out/ is the demo's own: each demo replaces the last one's. A folder given with --out may hold
  // another run's results, which are kept unless --force (issue 20).
  run.force = replace;
  run.plots = true;
  run.print_summary = false; // a few lines below instead of the whole summary.json
  const fs::path out(out_dir);
  Scene scene = load_scene_with_overrides(run);
  check_output_folder(out, run.force, ""); // refused in one line, before the notices below
  try {
    find_ffmpeg();
    run.movie = (out / "movie.mp4").string();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: %s: writing PNG frames only\n", e.what());
  }
  constexpr int kFrames = 300; // 10 s of movie at 30 fps
  if (scene.type() == "couette") {
    // Only the cell has a prepared state to cache (a collision or box scene refuses --cache).
    run.cache = (fs::path(out_dir) / "cache").string();
    // From a steady state (shipped, or rebuilt into the cache), a wall travel of 60: the
    // profiles average 200 samples of a steady state and settle on their reference lines.
    // About a minute on two cores for R25, most of it drawing.
    run.from = steady_start_for_demo(scene_path, scene, fs::path(run.cache)).string();
    const double travel = 60;
    const World w = build_annulus(scene);
    const double V = scene.num("drive.V_theta") > 0 ? scene.num("drive.V_theta") : 1.0;
    const auto steps = static_cast<long long>(std::ceil(travel / (V * w.dt())));
    run.steps = steps;
    run.frames = std::max(1LL, steps / kFrames);
  } else {
    const World w = scene.type() == "collision" ? build_collision(scene) : build_box(scene);
    const long long steps = static_cast<long long>(steps_for(scene, w, 3000));
    run.steps = steps;
    run.frames = std::max(1LL, steps / kFrames);
  }
  // Ctrl-C or SIGTERM: the frames so far and the movie are closed, the state saved, exit
  // 130 / 143 (run_command's contract).
  install_interrupt_handlers();
  std::fprintf(stderr, "couette: headless run of %s: frames every %lld steps into %s\n",
               scene_path.c_str(), run.frames, (out / "frames").string().c_str());
  const int code = run_command(run);
  if (code == 0) print_demo_outputs(scene_path, run, out);
  return code;
}

int default_command(bool headless) {
  const fs::path scene = find_default_scene();
  if (!headless)
    if (const std::optional<int> code = open_default_window(scene)) return *code;
  return headless_demo(scene.string(), {}, "out", true);
}

} // namespace couette::app
