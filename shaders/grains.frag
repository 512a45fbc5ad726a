#version 330 core
in vec2 local_px;
in float radius_px;
in vec4 v_fill;

uniform float outline_px;      // width of the darker rim that separates touching grains
uniform float outline_shade;   // rim colour = fill * outline_shade

out vec4 colour;

void main() {
  float d = length(local_px);
  // Coverage of a one-pixel-wide box filter across the edge: 1 inside, 0 outside.
  float cover = clamp(radius_px - d + 0.5, 0.0, 1.0);
  if (cover <= 0.0) discard;
  // The rim shrinks on grains only a few pixels wide, else they would be all rim.
  float rim = min(outline_px, 0.2 * radius_px);
  float inside = clamp(radius_px - rim - d + 0.5, 0.0, 1.0);
  vec3 c = mix(v_fill.rgb * outline_shade, v_fill.rgb, inside);
  colour = vec4(c, v_fill.a * cover);
}
