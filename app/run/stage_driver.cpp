#include "app/run/stage_driver.hpp"

namespace couette::app {

void set_checkpoint_cadence(StageDriver& d, const Scene& scene) {
  d.checkpoint_every = static_cast<std::uint64_t>(scene.integer("output.checkpoint_every"));
  d.checkpoint_seconds = scene.num("output.checkpoint_seconds");
}

} // namespace couette::app
