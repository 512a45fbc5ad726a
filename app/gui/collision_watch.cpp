#include "app/gui/collision_watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/contact_law.hpp"

namespace couette::app {

CollisionWatch::CollisionWatch(const Scene& s) {
  const std::string normal = s.str("material.normal");
  const double e = s.num("material.e");
  // Clipped: the SPEC's law restitutes more than its e (the force ends before the overlap).
  law = normal == "clipped" ? clipped_restitution(e) : e;
  char b[48];
  std::snprintf(b, sizeof b, "%s e %.2f", normal == "clipped" ? "clipped," : "", e);
  law_name = b;
}

const char* to_string(CollisionWatch::Phase p) {
  switch (p) {
    case CollisionWatch::Phase::Approach: return "approach";
    case CollisionWatch::Phase::Contact: return "contact";
    case CollisionWatch::Phase::Apart: return "apart";
  }
  return "?";
}

void CollisionWatch::update(const Snapshot& s) {
  if (s.x.size() < 2) return;
  if (s.time < t_last_) phase = Phase::Approach, restitution = -1; // reset
  t_last_ = s.time;
  const double dx = s.x[1] - s.x[0], dy = s.y[1] - s.y[0], d = std::hypot(dx, dy);
  const double nx = dx / d, ny = dy / d;
  // Approach speed along the line of centres (positive while closing).
  const auto closing = [&](const double(&v)[2][2]) {
    return (v[0][0] - v[1][0]) * nx + (v[0][1] - v[1][1]) * ny;
  };
  double now[2][2];
  for (int k = 0; k < 2; ++k) now[k][0] = s.vx[std::size_t(k)], now[k][1] = s.vy[std::size_t(k)];
  const bool touching = !s.contacts.empty();
  // Opening apart without a snapshot in contact: the whole contact fell between two frames.
  const bool passed =
      phase == Phase::Approach && !touching && closing(now) < 0 && closing(v_before) > 0;
  if (phase == Phase::Approach && touching) phase = Phase::Contact;
  else if (phase == Phase::Approach && !passed)
    std::copy(&now[0][0], &now[0][0] + 4, &v_before[0][0]);
  if ((phase == Phase::Contact && !touching) || passed) {
    phase = Phase::Apart;
    std::copy(&now[0][0], &now[0][0] + 4, &v_after[0][0]);
    // The velocities of free flight are constant: the instants sampled do not matter.
    const double before = closing(v_before);
    restitution = before > 0 ? -closing(v_after) / before : -1;
  }
}

} // namespace couette::app
