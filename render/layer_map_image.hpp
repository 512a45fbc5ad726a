#pragma once
// The layer map (Snapshot::layer_map) as a picture: arc length along the inner wall to the
// right, r - Ri upwards (the wall at the bottom), density of centres in magma, scaled to the
// 99.5th percentile of the flowing grains' bins (r - Ri above flowing_from) so that a few hot
// bins, and the wall grains that stand still in this frame, do not wash out the layers. CPU only: the window
// uploads it as a texture, `couette run --layer-map` writes it as a PNG.
#include "render/colormap.hpp"
#include "render/image_io.hpp"
#include "sim/snapshot.hpp"

namespace couette {

// Density shown at the top of the colour scale (0 when the map is empty).
float layer_map_scale(const SnapshotLayerMap&);
// `px_per_d` pixels per grain diameter on both axes; short white ticks at every whole d of
// r - Ri on the left edge. An empty map gives a 1x1 black image.
RgbImage layer_map_image(const SnapshotLayerMap&, int px_per_d = 40);

} // namespace couette
