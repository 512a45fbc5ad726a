#pragma once
// What the collision scene teaches, read off the snapshots the window draws: the two grains'
// velocities before the contact and after it, and the restitution they give (separation over
// approach speed along the line of centres) beside the law's closed form.
#include <string>

#include "sim/scene.hpp"
#include "sim/snapshot.hpp"

namespace couette::app {

struct CollisionWatch {
  enum class Phase { Approach, Contact, Apart } phase = Phase::Approach;
  double v_before[2][2] = {}, v_after[2][2] = {}; // [grain][x, y]
  double restitution = -1;                        // measured; -1 until the grains are apart
  double law = -1;                                // the scene's law (sim/contact_law.hpp)
  std::string law_name;
  explicit CollisionWatch(const Scene&);
  // Called with each new snapshot; a reset (time going back) starts again.
  void update(const Snapshot&);

private:
  double t_last_ = -1;
};

const char* to_string(CollisionWatch::Phase);

} // namespace couette::app
