#pragma once
// Checkpoints: one versioned binary file with everything a run needs to continue exactly
// (grains with their Gear derivatives, walls, domain, configuration, the neighbour list with
// the contact histories and the private neighbour state, time, step, the scene, and a free
// text of protocol metadata). Loading and stepping gives the same state, bit for bit, as never
// having stopped. Written atomically (temporary file, then rename): a kill leaves either the
// old file or the new one, never half of one.
#include <stdexcept>
#include <string>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette {

// A file that is not a checkpoint, a truncated or corrupted one, or one of another version.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// 2: WorldConfig's clip_normal and gravity; no max-overlap pair index.
// 3: the wall control's inputs (WallDrive) apart from the measured Walls; no cutoff pad.
// 4: the protocol state (`state`, sim/run_state.hpp) after the metadata, for --resume.
inline constexpr std::uint32_t kCheckpointVersion = 4;

struct Checkpoint {
  Scene scene;            // the scene the state was made with (source: the checkpoint path)
  std::string meta;       // protocol metadata (JSON text), e.g. what phase produced the state
  std::string state = {}; // protocol state for --resume (sim/run_state.hpp); empty: none
};

struct CheckpointIO {
  static void save(const World& w, const Checkpoint& info, const std::string& path);
  // Throws CheckpointError with a one-line reason naming the file.
  static World load(const std::string& path, Checkpoint* info = nullptr);
  // In-memory forms (tests, and the GUI's undo-free "save state now").
  static std::string serialize(const World& w, const Checkpoint& info);
  static World deserialize(const std::string& bytes, const std::string& name,
                           Checkpoint* info = nullptr);
  // Continues a state with another integrator, time step or skin. A Gear state becomes a Verlet
  // one by dropping its third derivatives; a Verlet state starts Gear's at zero, and both take
  // the accelerations of the current forces before the next step. A new dt changes no stored
  // quantity (derivatives are stored unscaled), a new skin only the next neighbour list (a
  // rebuild keeps the contact histories). Nothing changes when all three are the state's own.
  static void change_stepping(World& w, Integrator integrator, double dt_over_tc, double skin);
};

inline void save_checkpoint(const World& w, const Checkpoint& info, const std::string& path) {
  CheckpointIO::save(w, info, path);
}
inline World load_checkpoint(const std::string& path, Checkpoint* info = nullptr) {
  return CheckpointIO::load(path, info);
}

} // namespace couette
