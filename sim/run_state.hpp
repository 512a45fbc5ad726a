#pragma once
// The protocol state that a periodic checkpoint carries beside the world (Checkpoint::state), so
// that `couette run --resume DIR` continues a run where it stopped: the stage, the private
// bookkeeping of Preparation and ShearRun, the profile sums. Restored, the run ends with the
// same numbers, bit for bit, as one that never stopped (doubles travel as their bits in CBOR).
#include <string>

#include <nlohmann/json.hpp>

#include "sim/checkpoint.hpp"
#include "sim/energy_ledger.hpp"
#include "sim/layer_map.hpp"
#include "sim/profiles.hpp"
#include "sim/protocol.hpp"

namespace couette {

struct RunStateIO {
  static nlohmann::json save(const Preparation&);
  static nlohmann::json save(const ShearRun&);
  static nlohmann::json save(const ProfileAccumulator&);
  static nlohmann::json save(const WallSlip&);
  static nlohmann::json save(const LayerMap&);
  static nlohmann::json save(const EnergyLedger&);
  // The objects must have been constructed on the restored world with the saved parameters;
  // these replace everything they derived from it. Throw CheckpointError naming `name`.
  static void restore(Preparation&, const nlohmann::json&, const std::string& name);
  static void restore(ShearRun&, const nlohmann::json&, const std::string& name);
  static void restore(ProfileAccumulator&, const nlohmann::json&, const std::string& name);
  static void restore(WallSlip&, const nlohmann::json&, const std::string& name);
  // The map must have the saved bins (the same cell and LayerMapOptions).
  static void restore(LayerMap&, const nlohmann::json&, const std::string& name);
  static EnergyLedger energy_ledger(const nlohmann::json&, const std::string& name);
  static nlohmann::json params(const ShearParams&);
  static ShearParams shear_params(const nlohmann::json&, const std::string& name);
  static nlohmann::json options(const ProfileOptions&);
  static ProfileOptions profile_options(const nlohmann::json&, const std::string& name);
  // The parameters and profile options inside a save(ShearRun), to construct the run that
  // restore() then fills.
  static ShearParams saved_shear_params(const nlohmann::json& shear_run, const std::string& name);
  static ProfileOptions saved_profile_options(const nlohmann::json& shear_run,
                                              const std::string& name);
};

// Checkpoint::state bytes of a JSON object (CBOR: exact doubles, NaN included) and back.
std::string encode_run_state(const nlohmann::json&);
// Throws CheckpointError naming `name` when the bytes are not a run state.
nlohmann::json decode_run_state(const std::string& bytes, const std::string& name);

} // namespace couette
