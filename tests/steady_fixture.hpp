#pragma once
// The shipped steady state of the R25 cell (assets/steady/couette_R25.ckpt), which the window
// starts from, opened the way the window opens it.
#include <optional>
#include <string>

#include "app/run/steady_start.hpp"
#include "sim/scene.hpp"

namespace couette::testing {

struct ShippedSteady {
  Scene scene;
  std::optional<app::SteadyState> state; // empty if the file is refused, with the reason in why
  std::string why;
};

inline ShippedSteady shipped_R25_steady() {
  const std::string root = COUETTE_SOURCE_DIR;
  ShippedSteady s{load_scene(root + "/assets/scenes/couette_R25.toml"), std::nullopt, ""};
  s.state = app::load_steady(s.scene, root + "/assets/steady/couette_R25.ckpt", &s.why);
  return s;
}

} // namespace couette::testing
