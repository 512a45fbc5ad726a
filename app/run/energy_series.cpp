#include "app/run/energy_series.hpp"

#include <cmath>
#include <cstdio>

#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"
#include "sim/run_state.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

void EnergySeries::row() {
  if (!on_) return;
  const EnergyLedger& l = w_.ledger();
  char b[256];
  std::snprintf(b, sizeof b, "%.8g,%.6g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g\n", w_.time() - t0_,
                std::fabs(V_) * (w_.time() - t0_), l.work_in(), l.dissipated_normal,
                l.dissipated_friction, l.stored_change(), l.residual(),
                l.work_in() != 0 ? l.residual() / l.work_in() : 0.0);
  csv_ += b;
}

json EnergySeries::save() const {
  if (!on_) return nullptr;
  return {{"t0", t0_}, {"csv", csv_}, {"ledger", RunStateIO::save(w_.ledger())}};
}

void EnergySeries::restore(const json& j, const std::string& name) {
  if (!on_ || j.is_null()) return; // a checkpoint of a run without the ledger, or before it
  try {
    t0_ = j.at("t0").get<double>();
    csv_ = j.at("csv").get<std::string>();
    w_.restore_energy_ledger(RunStateIO::energy_ledger(j.at("ledger"), name));
  } catch (const json::exception&) {
    throw CheckpointError(name + ": checkpoint's energy series is corrupt");
  }
}

void EnergySeries::finish(const fs::path& out, json& j) {
  if (!on_) return;
  row();
  write_file_atomic((out / "energy.csv").string(),
                    "time,wall_travel,work_in,dissipated_normal,dissipated_friction,stored_"
                    "change,residual,residual_over_work_in\n" +
                        csv_);
  const EnergyLedger& l = w_.ledger();
  j["energy_ledger"] = {
      {"work_in", l.work_in()},
      {"work_inner_wall", l.work_inner},
      {"work_outer_wall", l.work_outer},
      {"pressure_work", l.pressure_work},
      {"dissipated_normal", l.dissipated_normal},
      {"dissipated_friction", l.dissipated_friction},
      {"stored_change", l.stored_change()},
      {"residual", l.residual()},
      {"residual_over_work_in", l.work_in() != 0 ? l.residual() / l.work_in() : 0.0},
      {"series", (out / "energy.csv").string()}};
}

} // namespace couette::app
