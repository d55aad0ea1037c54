#version 330 core
// World-sized markers as point sprites: size in metres -> pixels (at least 3).
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_rgba;
layout(location = 2) in vec2 a_size_shape;
uniform mat4 u_viewproj;
uniform float u_focal_px;  // proj[1][1] * viewport_height / 2
out vec4 v_rgba;
flat out int v_shape;
void main() {
  gl_Position = u_viewproj * vec4(a_pos, 1.0);
  gl_PointSize = clamp(a_size_shape.x * u_focal_px / max(gl_Position.w, 1e-3), 3.0, 96.0);
  v_rgba = a_rgba;
  v_shape = int(a_size_shape.y + 0.5);
}
