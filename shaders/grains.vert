#version 330 core
// One instanced quad per grain; the disk itself is cut out in grains.frag.
layout(location = 0) in vec2 corner;  // quad corner in [-1, 1]^2
layout(location = 1) in vec3 grain;   // centre x, y and radius, world units
layout(location = 2) in vec4 fill;    // RGBA, normalised bytes

uniform mat3 world_to_clip;
uniform float pixels_per_unit;

out vec2 local_px;     // fragment offset from the centre, in pixels
out float radius_px;
out vec4 v_fill;

void main() {
  // One pixel of margin so the anti-aliased rim is not clipped by the quad.
  float half_size = grain.z + 1.0 / pixels_per_unit;
  vec2 p = grain.xy + corner * half_size;
  local_px = corner * half_size * pixels_per_unit;
  radius_px = grain.z * pixels_per_unit;
  v_fill = fill;
  gl_Position = vec4((world_to_clip * vec3(p, 1.0)).xy, 0.0, 1.0);
}
