#version 330 core
// One full-screen triangle at the far plane (drawn after the opaque geometry, so only
// uncovered pixels are shaded). The view ray is interpolated from the corners.
uniform mat4 u_inv_viewproj;
out vec3 v_dir;
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  vec4 a = u_inv_viewproj * vec4(p, -1.0, 1.0);
  vec4 b = u_inv_viewproj * vec4(p, 1.0, 1.0);
  v_dir = b.xyz / b.w - a.xyz / a.w;
  gl_Position = vec4(p, 1.0, 1.0);
}
