#pragma once
// Starting where the physics is: a steady state of the scene (the shipped one in
// assets/steady/, or one rebuilt into the prepared-state cache), with the wall travel done at
// its drive, so that a run from it has no transient left. A state of another checkpoint
// version, another scene or another V_theta is never used: the caller rebuilds it, with a
// message saying why.
#include <filesystem>
#include <optional>
#include <string>

#include "sim/checkpoint.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

// Metadata of a checkpoint written during shear: the drive and the wall travel since its last
// change, which a later run at the same drive counts towards its transient.
std::string shear_meta(double V_theta, double P, double travel_since_change);
// The wall travel a checkpoint has already done at the scene's drive (V_theta, P, mu): 0 for a
// prepared state, another drive, or metadata without it.
double travel_at_drive(const Checkpoint&, const Scene&);

// assets/steady/<scene.name>.ckpt beside the scene's folder (assets/scenes/).
std::filesystem::path shipped_steady_path(const std::filesystem::path& scene_file, const Scene&);
// DIR/<scene.name>-<preparation hash>-V<V_theta>-steady.ckpt
std::filesystem::path steady_cache_path(const Scene&, const std::filesystem::path& dir);

struct SteadyState {
  World world;
  double travel = 0; // wall travel since the drive last changed
  std::filesystem::path file;
};
// The state in `file` if it is a checkpoint of this version, made with the scene's
// preparation keys and V_theta, past the transient (travel >= steady.transient_travel);
// nothing otherwise, with the reason in `why`.
std::optional<SteadyState> load_steady(const Scene&, const std::filesystem::path& file,
                                       std::string* why);
// The shipped state, else the cached one; `note` says which was used or why neither was.
std::optional<SteadyState> find_steady(const Scene&, const std::filesystem::path& shipped,
                                       const std::filesystem::path& cache_dir, std::string* note);

} // namespace couette::app
