#version 330 core
// One instanced quad per segment (contacts, sector edges), widened across its direction.
layout(location = 0) in vec2 corner;   // x: -1 at the start, +1 at the end; y: across
layout(location = 1) in vec4 ends;     // x0, y0, x1, y1, world units
layout(location = 2) in float half_width; // world units
layout(location = 3) in vec4 tint;     // RGBA, normalised bytes

uniform mat3 world_to_clip;
uniform float pixels_per_unit;

out float across_px;   // signed distance from the axis, in pixels
out float half_px;
out vec4 v_tint;

void main() {
  vec2 a = ends.xy, b = ends.zw;
  vec2 dir = b - a;
  float len = length(dir);
  dir = len > 0.0 ? dir / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-dir.y, dir.x);
  // Never thinner than about a pixel: a thinner line would flicker in and out between frames.
  half_px = max(half_width * pixels_per_unit, 0.6);
  float margin = (half_px + 1.0) / pixels_per_unit;
  float t = 0.5 * (corner.x + 1.0);
  vec2 p = mix(a, b, t) + nrm * corner.y * margin;
  across_px = corner.y * margin * pixels_per_unit;
  v_tint = tint;
  gl_Position = vec4((world_to_clip * vec3(p, 1.0)).xy, 0.0, 1.0);
}
