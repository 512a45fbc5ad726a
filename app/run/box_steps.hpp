#pragma once
// The steps of a box run without frames: in chunks, with a progress line on stderr, a copy of
// the last good state (written to DIR/last_good.ckpt at a blow-up, as for the annular cell),
// and a checkpoint plus Interrupted at Ctrl-C or SIGTERM.
#include <cstdint>
#include <filesystem>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

void run_box_steps(World& w, const Scene& scene, std::uint64_t steps,
                   const std::filesystem::path& out, bool quiet);

} // namespace couette::app
