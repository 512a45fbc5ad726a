#pragma once
// The annular-cell commands of `couette`: prepare, run (from a checkpoint or after preparing),
// sweep, compare-sectors. Parsing stays in main.cpp; these return the process exit code.
#include <string>
#include <vector>

#include "sim/scene.hpp"

namespace couette::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitBlowUp = 3;

struct CouetteOptions {
  std::string scene_path;
  std::vector<std::string> sets;
  std::string out;
  long long steps = -1;
  double time = -1;
  bool quiet = false;
  std::string from;          // checkpoint to start from
  bool until_steady = false; // run the transient then the measurement of the SPEC
  std::vector<double> V;     // sweep values
};

Scene load_couette_scene(const CouetteOptions& o); // scene file + --set, validated

int couette_prepare(const CouetteOptions& o);
int couette_run(const CouetteOptions& o);
int couette_sweep(const CouetteOptions& o);
int couette_compare_sectors(const std::string& a, const std::string& b);

} // namespace couette::app
