#pragma once
// Fills the part of a Snapshot that the World alone knows: grains, contacts, walls, clock.
// Profiles, S running averages and steady-state progress belong to the measurement code, which
// adds them on top (SimThread takes a richer fill function when there is one).
#include "sim/profiles.hpp"
#include "sim/protocol.hpp"
#include "sim/snapshot.hpp"
#include "sim/world.hpp"

namespace couette::app {

void fill_snapshot(const World&, Snapshot&);

// Fills the profiles (smoothed and fine), and the reference relations under the column names the
// plots read (render/plots.cpp): sigma_rt = S (Ri/r)^2, sigma_rr = P, v_theta = Eq. fitv with
// the fitted V+, nu = nu_max - a I, and the mu*(I) line as columns I (ascending) and mu_eff.
// Leaves the profiles empty when the accumulator has no sample yet.
void fill_profiles(Snapshot&, const ProfileAccumulator&, const CellParams&, double S);

// The whole measurement view of a ShearRun (headless frames): grains from the world, S from the
// torque averaged over the run, its profiles, phase and progress.
void fill_shear_snapshot(const World&, const ShearRun&, Snapshot&);

} // namespace couette::app
