#pragma once
// The output files and summary fields of a shear run, written at the edge: sim/protocol.hpp
// returns the measurements (ShearRun::result) as structs, this writes them as CSV and JSON.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sim/protocol.hpp"
#include "sim/world.hpp"

namespace couette::app {

// Output files of a shear run in DIR: profiles.csv, profiles_fine.csv, law.csv, reference.csv;
// returns the summary.json additions (V_theta, R_i, R_o_mean, sector, S, S_profile, samples,
// wall_travel, lambda_loc, the inertial fit with its range and point count, ...).
nlohmann::json write_shear_outputs(const std::filesystem::path& dir, const ShearRun& run,
                                   const World& w);

} // namespace couette::app
