#pragma once
// The annular-cell commands of `couette`: prepare, run (from a checkpoint or after preparing),
// resume, sweep, compare-sectors. Parsing stays in app/cli/; these return the process exit code.
// One file a command (prepare_command, run_command, resume_command, sweep_command,
// compare_sectors), their stages in cell_stages.hpp, the output folder in run_folder.cpp.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/run/summary.hpp"
#include "sim/checkpoint.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"
#include "sim/snapshot.hpp"

namespace couette::app {

struct CouetteOptions {
  std::string scene_path;
  std::vector<std::string> sets;
  std::string out;
  long long steps = -1;
  double time = -1;
  bool quiet = false;
  bool print_summary = true; // summary.json on stdout at the end (unless quiet)
  std::string from;          // checkpoint to start from
  std::string resume; // output folder of an interrupted run: continue from its checkpoint.ckpt
  // The command --resume was given to ("run", "prepare"): a folder of the other is refused.
  // Empty: either (a campaign's run continues whatever it left).
  std::string resume_as;
  bool until_steady = false; // run the transient then the measurement of the SPEC
  bool layer_map = false;    // layer_map.csv and .png: density of centres near the inner wall
  std::vector<double> V;     // sweep values
  bool force = false;        // run although the cost estimate is absurd (cost_estimate.hpp)
  std::string cost_note;     // the estimate's line, printed once the world exists
  // Prepared-state cache (app/run/prepared_cache.hpp): a run without --from loads the state from
  // there when it matches the scene, and stores a fresh preparation there. Empty: no cache.
  std::filesystem::path cache_dir;
  // Frames of the shear: on_frame gets a snapshot (grains, S, profiles so far) at its start and
  // every frame_every steps; it runs on the stepping thread, so it should hand the drawing off.
  std::uint64_t frame_every = 0;
  std::function<void(const Snapshot&)> on_frame;
};

// Draws layer_map.png. run/ sees no render/: the command line installs the painter of
// app/record/ once at start where the build has one; without it `--layer-map` writes the CSV.
using LayerMapPainter = std::function<void(const SnapshotLayerMap&, const std::filesystem::path&)>;
void set_layer_map_painter(LayerMapPainter);

// The scene file (or the defaults) with --set, --steps and --time applied, validated.
Scene load_scene_with_overrides(const CouetteOptions& o);
Scene load_couette_scene(const CouetteOptions& o); // the same, and it must be a couette scene
// Seconds as "1h02m", "3m05s" or "42s" ("?" when unknown), for progress lines and ETAs.
std::string hms(double seconds);
// The steps a scene asks for: run.steps, else run.time over dt, else `fallback`.
std::uint64_t steps_for(const Scene& s, const World& w, std::uint64_t fallback);
// Removes the outputs an earlier run left in `out` (summary, checkpoints, profiles), so that a
// new run that fails leaves no older results beside its summary; `keep` (e.g. the --from
// checkpoint) stays.
void clear_stale_outputs(const std::filesystem::path& out, const std::string& keep);
// Refuses (SceneError, one line saying what --force would replace) an output folder that holds
// another run's results (summary.json, final.ckpt) or an interrupted run
// (checkpoint.ckpt), unless `force`, or the new run starts from a checkpoint in that folder
// (`from`: it continues what is there, e.g. run --from D/prepared.ckpt --out D).
void check_output_folder(const std::filesystem::path& out, bool force, const std::string& from);

// A couette state from a checkpoint for this scene: the geometry, material and neighbour
// settings must be the checkpoint's (SceneError naming the key otherwise); the integrator and dt
// are switched to the scene's, and so is the skin unless run.adapt_skin keeps the checkpoint's.
World continue_from_checkpoint(const Scene& scene, const std::string& path,
                               Checkpoint* info = nullptr);

int couette_prepare(const CouetteOptions& o);
int couette_run(const CouetteOptions& o);
// Continues the run or preparation in o.resume from its periodic checkpoint, into that folder;
// ends with the numbers of a run that never stopped, bit for bit.
int couette_resume(const CouetteOptions& o);
int couette_sweep(const CouetteOptions& o);
int couette_compare_sectors(const std::string& a, const std::string& b);

} // namespace couette::app
