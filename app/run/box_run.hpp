#pragma once
// `couette run` of a box or collision scene; the annular cell's run is couette_run
// (app/run/couette_commands.hpp). Both take their frames through a callback, so that run/ needs
// no renderer: the command line (app/cli/run_command.cpp) hands them to the recorder and VTK.
#include <cstdint>
#include <filesystem>
#include <functional>

#include "app/run/couette_commands.hpp"
#include "sim/scene.hpp"
#include "sim/snapshot.hpp"
#include "sim/world.hpp"

namespace couette::app {

struct BoxFrames {
  std::uint64_t every = 0; // a snapshot every this many steps (and one of the start)
  // Null: no frames. `end`: the last state of the run, which every output keeps.
  std::function<void(const Snapshot&, bool end)> on_frame;
  // Once summary.json is written, on every exit path (the outputs say what they wrote).
  std::function<void()> finish = [] {};
};

// Steps the scene (run.steps, else run.time, else 1000 steps) or, for a collision, until the
// grains separate; writes out/summary.json on every exit path and returns the exit code.
// `o` gives quiet and print_summary.
int box_run(const Scene& scene, const std::filesystem::path& out, const CouetteOptions& o,
            const BoxFrames& frames);

// run.steps, else run.time over dt, else `fallback`.
std::uint64_t steps_for(const Scene& s, const World& w, std::uint64_t fallback);

} // namespace couette::app
