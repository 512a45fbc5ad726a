#pragma once
// The stages of the cell's commands (app/run/couette_commands.hpp), shared by the files of those
// commands: a preparation and a shear, each stepped by the StageDriver, and how a run gets the
// world it shears. Each returns or throws what stopped it; the commands pass that to fail().
#include <cstdint>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/couette_commands.hpp"
#include "app/run/progress.hpp"
#include "app/run/stage_state.hpp"
#include "app/run/summary.hpp"
#include "sim/annulus.hpp"
#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

// Preparation with progress; returns its report. Throws what the world throws. `context`: what
// a periodic checkpoint needs to resume the command; `resumed`: the state of such a checkpoint,
// read from the file `resumed_from`.
PrepareReport prepare_world(World& w, const Scene& scene, Progress& pr,
                            const std::filesystem::path& out, const std::string& label,
                            StageContext context, const CheckpointState* resumed = nullptr,
                            const std::string& resumed_from = "");
// The end of a run's preparation: prepared.ckpt in `out`, the cache's copy where `cache` is
// set, and what the shear then starts from in `start`.
void finish_preparation(World& w, const Scene& scene, const std::filesystem::path& out,
                        const PrepareReport& rep, double seconds,
                        const std::filesystem::path& cache, Progress& pr, ShearStart& start);
// The world a run or sweep starts from (a checkpoint, the cache, or a fresh preparation saved in
// out), or nothing, with the exit code in `code`, after a blow-up or a signal while preparing.
std::optional<World> start_or_report(const CouetteOptions& o, const Scene& scene,
                                     const std::filesystem::path& out, Progress& pr,
                                     ShearStart& start, int& code);
// A run's preparation stopped by a blow-up or a signal: reported on stderr and in summary.json
// (so a sweep or run that dies early still leaves its status behind); the exit code.
int stopped_preparing(std::exception_ptr stopped, const Scene& scene,
                      const std::filesystem::path& out);
// The prepare command from a built world (with its layout), or from a periodic checkpoint's
// state (`resumed`).
int prepare_body(World& w, const Scene& scene, const CouetteOptions& o,
                 const std::filesystem::path& out, Progress& pr,
                 const std::optional<AnnulusLayout>& layout, const CheckpointState* resumed,
                 const std::string& resumed_from);

struct ShearOutcome {
  int code = kExitOk;
  nlohmann::json summary;
};
// One shear run at the scene's V_theta from the world's state (which `start` describes),
// writing everything into `out`. `context` and `resumed` as for prepare_world.
ShearOutcome shear(World& w, const Scene& scene, const CouetteOptions& o,
                   const std::filesystem::path& out, Progress& pr, const std::string& label,
                   const ShearStart& start, StageContext context,
                   const CheckpointState* resumed = nullptr, const std::string& resumed_from = "");
// What a periodic checkpoint of `run` needs besides the stage's state to resume the command.
StageContext run_context(const CouetteOptions& o, const Scene& scene);

// The estimate of a run or prepare command (`shear`: with its shear; `runs` of them): refused
// when absurd (issue 20), else its line for Progress::note.
std::string check_couette_cost(const CouetteOptions& o, const Scene& s, bool shear, int runs = 1);

} // namespace couette::app
