#pragma once
// Fills the part of a Snapshot that the World alone knows: grains, contacts, walls, clock.
// Profiles, S running averages and steady-state progress belong to the measurement code, which
// adds them on top (SimThread takes a richer fill function when there is one).
#include "sim/snapshot.hpp"
#include "sim/world.hpp"

namespace couette {

void fill_snapshot(const World&, Snapshot&);

} // namespace couette
