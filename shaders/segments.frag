#version 330 core
in float across_px;
in float half_px;
in vec4 v_tint;

out vec4 colour;

void main() {
  float cover = clamp(half_px - abs(across_px) + 0.5, 0.0, 1.0);
  if (cover <= 0.0) discard;
  colour = vec4(v_tint.rgb, v_tint.a * cover);
}
