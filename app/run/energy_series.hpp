#pragma once
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/world.hpp"

namespace couette::app {

// The energy ledger of a shear run (run.energy_ledger): restarted at its start, a row of
// DIR/energy.csv after every chunk of steps, the totals in summary.json.
class EnergySeries {
public:
  EnergySeries(World& w, bool on, double V) : w_(w), on_(on), V_(V), t0_(w.time()) {
    if (on_) w_.set_energy_ledger(true);
  }
  void row();
  // What --resume needs to continue the series: its rows so far, its origin in time and the
  // ledger's sums (the resumed run's energy.csv and totals are then a whole run's, bit for bit).
  nlohmann::json save() const;
  void restore(const nlohmann::json& j, const std::string& name);
  // The last row, DIR/energy.csv and the summary's "energy_ledger" in `j`.
  void finish(const std::filesystem::path& out, nlohmann::json& j);

private:
  World& w_;
  bool on_;
  double V_, t0_;
  std::string csv_;
};

} // namespace couette::app
