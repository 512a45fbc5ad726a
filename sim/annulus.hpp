#pragma once
// The annular shear cell of the SPEC (Fig. 1 of Koval et al. 2009): two rough walls made of
// glued, contiguous, polydisperse grains on the circles r = Ri (rotating) and r = Ro (pressure
// controlled), and the flowing grains deposited at rest and without contact between them, in
// the periodic sector 0 <= theta < Theta.
#include <cstdint>
#include <vector>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette {

struct AnnulusSpec {
  double Ri = 25;        // inner wall radius (wall grain centres)
  double sector = 0.25;  // Theta / 2 pi
  double Ro_over_Ri = 2; // outer wall radius at rest over Ri: the outer ring is contiguous there
  std::size_t n = 1500;  // flowing grains
  double d_min = 0.8, d_max = 1.2;
  std::uint64_t seed = 1;
  double V_theta = 0; // inner wall velocity Omega Ri (0 while preparing)
  double P = 1, gp = 10;
  double Theta() const;
};
AnnulusSpec annulus_spec(const Scene&);

// What the builder decided, for messages and summaries.
struct AnnulusLayout {
  double Theta = 0;
  double Ro_rest = 0;  // radius at which the outer ring is contiguous (Ro_over_Ri Ri)
  double Ro_start = 0; // radius of the outer wall at deposition
  double inner_scale = 1, outer_scale = 1; // diameter scale that closes each ring exactly
  std::size_t inner_grains = 0, outer_grains = 0;
  double deposit_fraction = 0; // solid fraction of the deposit between the walls
};

// Diameters of a contiguous ring of grains on the circle of radius R over the angle Theta
// (the ring closes on itself across the seam): random sizes in [d_min, d_max], then all scaled
// by one factor (returned in `scale`, close to 1) so that neighbours touch exactly. Returns the
// centre angles in `phi` (first centre at half its own angular extent past 0).
std::vector<double> contiguous_ring(double R, double Theta, double d_min, double d_max,
                                    std::uint64_t seed, std::vector<double>& phi, double& scale);

// Builds the cell with the flowing grains at rest on rings spaced by more than d_max (no
// contact, none across the seam either) and the outer wall just outside them. Throws
// SceneError when cell.n grains do not fit with the outer ring closed enough to hold them.
World build_annulus(const AnnulusSpec&, const WorldConfig&, AnnulusLayout* layout = nullptr);
World build_annulus(const Scene&, AnnulusLayout* layout = nullptr);

} // namespace couette
