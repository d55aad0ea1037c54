#version 330 core
in vec3 v_dir;
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
out vec4 o_rgba;
void main() {
  vec3 d = normalize(v_dir);
  float up = clamp(d.z, 0.0, 1.0);
  vec3 col = mix(u_horizon, u_zenith, sqrt(up));
  float s = max(dot(d, u_sun_dir), 0.0);
  float s2 = s * s, s4 = s2 * s2, s8 = s4 * s4, s16 = s8 * s8;
  col += u_sun_rgb * (0.25 * s16 * s8 + 0.8 * s16 * s16 * s16 * s16);
  o_rgba = vec4(col, 1.0);
}
