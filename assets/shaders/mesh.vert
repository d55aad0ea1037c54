#version 330 core
// Instanced lit meshes. Per vertex: position and normal in the mesh frame. Per instance: the
// model matrix (four columns), the colour and the material (x: id).
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec4 i_m0;
layout(location = 3) in vec4 i_m1;
layout(location = 4) in vec4 i_m2;
layout(location = 5) in vec4 i_m3;
layout(location = 6) in vec4 i_rgba;
layout(location = 7) in vec4 i_mat;

uniform mat4 u_viewproj;

out vec3 v_pos;    // world
out vec3 v_nrm;    // world
out vec3 v_local;  // mesh frame
out vec4 v_rgba;
flat out int v_mat;

void main() {
  mat4 m = mat4(i_m0, i_m1, i_m2, i_m3);
  vec4 p = m * vec4(a_pos, 1.0);
  v_pos = p.xyz;
  v_nrm = transpose(inverse(mat3(m))) * a_nrm;
  v_local = a_pos;
  v_rgba = i_rgba;
  v_mat = int(i_mat.x + 0.5);
  gl_Position = u_viewproj * p;
}
