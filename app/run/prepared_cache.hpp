#pragma once
// Where a prepared state is kept between runs: the command line's `--cache` and the window's
// out/cache/ share it, so a cell is prepared once for every later run of the same keys.
#include <filesystem>
#include <optional>
#include <string>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

// A prepared state depends on the geometry, material, time step, neighbour settings, P, gp and
// the prepare.* thresholds, not on V_theta or what is measured afterwards. The cache file is
// DIR/<scene.name>-<16 hex digits of FNV-1a over those keys and the checkpoint version>.ckpt.
std::string preparation_hash(const Scene&);
// The keys a prepared state depends on. Not in it: drive.V_theta (shear only), steady.*,
// profile.* (measurement), run.steps / run.time, output.*, scene.name, box.* and collision.*.
bool affects_preparation(const std::string& key);
std::filesystem::path prepared_cache_path(const Scene&, const std::filesystem::path& dir);
// The cached state, or nothing when the file is absent, unreadable, of another version or made
// with other preparation keys (a hash collision or a hand-copied file: the keys are compared).
// `why` says which, for a message.
std::optional<World> load_prepared(const Scene&, const std::filesystem::path& file,
                                   std::string* why = nullptr);
// Atomic (CheckpointIO): a run killed while saving leaves no half file behind.
void save_prepared(const World&, const Scene&, const std::filesystem::path& file);

} // namespace couette::app
