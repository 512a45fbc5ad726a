#pragma once
// The cost of a command before it starts (issue 20, item 5): steps and particle-steps to the end
// of each stage, from the scene alone (no grain is built, so a cell of 10^6 grains costs nothing
// to estimate), printed at the start and refused when absurd unless the user insists (--force).
#include <string>
#include <vector>

#include "sim/scene.hpp"

namespace couette::app {

struct StageCost {
  std::string name; // "preparation", "shear", "run"
  double steps = 0;
  double grains = 0;
};

struct CostEstimate {
  std::string what; // "run of couette_R25.toml", "sweep of 3 speeds", ...
  double dt = 0;    // the step the stages take
  std::vector<StageCost> stages;
  // The key that makes the cost large, with its value, for the refusal's advice.
  std::string key_to_change;

  double particle_steps() const;
  double steps() const;
  // "about 3.1e9 particle-steps (preparation 2.0e6 steps, shear 1.0e6 steps, 1500 grains)".
  std::string describe() const;
};

// Past this many particle-steps a command is refused without --force: about 10^6 s (12 days) at
// 10^7 particle-steps per second, a fast core's rate on the default cell.
inline constexpr double kAbsurdParticleSteps = 1e13;

// What a couette command costs: the preparation (when `prepare`), then the shear: `fixed_steps`
// when > 0, else the steady-state protocol's travel (transient + measurement) at V_theta; `runs`
// shear runs (a sweep's speeds, or a campaign's runs) each of that cost.
CostEstimate estimate_couette(const Scene&, bool prepare, bool shear, double fixed_steps = 0,
                              int runs = 1);
// A box or collision run of `steps` steps.
CostEstimate estimate_steps(const Scene&, double steps);
// The step (dt) a scene's world will take, from its material and smallest grains.
double estimated_dt(const Scene&, bool preparation = false);

// Particle-steps per second of this machine: a small periodic box stepped for about 30 ms.
double measured_rate();

// Throws SceneError with the estimate and the key to change when it is absurd and `force` is
// not set; else returns the line to print once the command's input proved sound (the world
// built, the checkpoint loaded), so that a bad input still gets one line: "couette: WHAT: about
// N particle-steps (...), ~T on this machine at R particle-steps/s". Empty when quiet.
std::string check_cost(const CostEstimate&, bool force, bool quiet);

} // namespace couette::app
