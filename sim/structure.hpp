#pragma once
// The structure near the inner wall, defined once for every reader (colourings, layer map,
// slip, trails): the layer index of a grain and the local bond order |psi_6|.
#include <cstdint>
#include <vector>

#include "sim/snapshot.hpp"

namespace couette {

// The inner wall's grains are centred on the circle r = Ri with diameters about d, so its
// surface is at Ri + d/2 (units of d): layer k >= 1 holds the centres with
// r - Ri in [k - 1/2, k + 1/2) (a grain touching the wall grains has its centre near Ri + d).
inline constexpr double kInnerWallSurface = 0.5;
// Layer of a flowing grain at distance r - Ri from the wall's centre line; centres sunk
// between wall grains (r - Ri < 1/2) belong to the first layer.
int layer_index(double r_minus_Ri);

// |psi_6| of one grain over its contact neighbours: |sum_c exp(6 i phi_c)| / n_c, phi_c the
// direction of the bond to the partner (its periodic image across a seam). Contact neighbours
// are the honest choice for a dense packing: no cut-off to tune, and a rattler with fewer
// than two contacts has no defined order (-1).
// Fills s.order from s.contacts and s.layer from the positions (needs s.Ri for an annular cell).
void fill_structure(Snapshot& s);

} // namespace couette
