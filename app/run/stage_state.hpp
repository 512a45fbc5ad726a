#pragma once
// The state that passes between the stages of a cell command (prepare, shear) and into a
// periodic checkpoint, typed. Each struct is written to and read from JSON in exactly one place
// (stage_state.cpp); the stages themselves never name a key.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/annulus.hpp"
#include "sim/protocol.hpp"

namespace couette::app {

// A preparation that ran in this command: what it reached and the wall-clock seconds it took.
struct PreparationRecord {
  PrepareReport report;
  double wall_seconds = 0;
};

// What a shear starts from, as its summary reports it (and a checkpoint carries it on).
struct ShearStart {
  std::string from;                             // the checkpoint it starts from (empty: unknown)
  bool from_cache = false;                      // `from` is the prepared-state cache's file
  std::optional<double> travel_before;          // wall travel `from` did at this drive (--from)
  std::optional<PreparationRecord> preparation; // prepared by this command
  std::string cached_as;                        // the preparation stored in the cache as this file
  static ShearStart from_file(std::string file) {
    ShearStart s;
    s.from = std::move(file);
    return s;
  }
};

// What a stage knows about the command it belongs to: enough to continue that command from a
// periodic checkpoint (`couette run --resume`).
struct StageContext {
  std::string command;      // "run", "prepare" or "sweep"
  std::string scene_source; // the scene file as the command named it
  // run and sweep: their options that change what the stage does.
  bool until_steady = false, layer_map = false;
  std::string cache; // prepared-state cache folder (empty: none)
  // prepare: the layout of the cell it built (its summary's fields).
  std::optional<AnnulusLayout> layout;
  std::string stage;        // "preparation" or "shear"
  std::uint64_t steps0 = 0; // the world's step count when the command's stepping began
  ShearStart start;         // shear: what it started from
};

// What a periodic checkpoint carries beside the world (Checkpoint::state).
struct CheckpointState {
  StageContext context;
  nlohmann::json stage_state; // the stage's own bookkeeping (RunStateIO: exact doubles)
  double wall_seconds = 0;    // spent by the command so far
};

// Checkpoint::state bytes and back; decode throws CheckpointError naming `name`.
std::string encode_checkpoint_state(const CheckpointState&);
CheckpointState decode_checkpoint_state(const std::string& bytes, const std::string& name);

// The summary's fields of a shear's start, of a preparation's report, of a cell's layout.
nlohmann::json start_json(const ShearStart&);
nlohmann::json report_json(const PrepareReport&);
nlohmann::json layout_json(const AnnulusLayout&);

// A checkpoint's metadata (Checkpoint::meta, JSON text): the stage that wrote it and, during
// shear, the drive and the wall travel since its last change, which a later run at the same
// drive counts towards its transient.
struct CheckpointMeta {
  std::string stage; // "prepared", "preparation", "shear", "box"
  struct Drive {
    double V_theta = 0, P = 0, travel_since_change = 0;
  };
  std::optional<Drive> drive;
  static CheckpointMeta of(std::string stage) { return {std::move(stage), std::nullopt}; }
  static CheckpointMeta shear(double V_theta, double P, double travel_since_change) {
    return {"shear", Drive{V_theta, P, travel_since_change}};
  }
  std::string text() const;
  // Empty stage for metadata that is not such JSON (older free text).
  static CheckpointMeta parse(const std::string& text);
};

} // namespace couette::app
