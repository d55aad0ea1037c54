#version 330 core
// Instanced lit meshes. Per vertex: position and normal in the mesh frame. Per instance: the
// model matrix (four columns), the colour and the material (x: id). The sun, ambient and fog
// terms are also computed here, for the materials that light per vertex (small or curved
// meshes: trunks, boxes, voxels, the vehicle) where per-pixel work dominates llvmpipe's frame.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec4 i_m0;
layout(location = 3) in vec4 i_m1;
layout(location = 4) in vec4 i_m2;
layout(location = 5) in vec4 i_m3;
layout(location = 6) in vec4 i_rgba;
layout(location = 7) in vec4 i_mat;

uniform mat4 u_viewproj;
uniform mat4 u_light_vp;
uniform vec3 u_eye;
uniform vec3 u_sun_dir;
uniform vec3 u_sky_amb;
uniform vec3 u_ground_amb;
uniform float u_fog_density;

out vec3 v_pos;    // world
out vec3 v_nrm;    // world
out vec3 v_local;  // mesh frame
out vec4 v_rgba;
flat out int v_mat;
out vec3 v_light;  // shadow-map coordinates
out vec3 v_amb;    // hemisphere ambient for the vertex normal
out float v_ndl;   // sun cosine for the vertex normal
out float v_fog;   // fog amount (0: none)

void main() {
  mat4 m = mat4(i_m0, i_m1, i_m2, i_m3);
  vec4 p = m * vec4(a_pos, 1.0);
  v_pos = p.xyz;
  v_nrm = transpose(inverse(mat3(m))) * a_nrm;
  v_local = a_pos;
  v_rgba = i_rgba;
  v_mat = int(i_mat.x + 0.5);
  vec3 n = normalize(v_nrm);
  v_amb = mix(u_ground_amb, u_sky_amb, 0.5 + 0.5 * n.z);
  v_ndl = max(dot(n, u_sun_dir), 0.0);
  vec3 e = p.xyz - u_eye;
  v_fog = 1.0 - exp(-dot(e, e) * (u_fog_density * u_fog_density));
  vec4 lp = u_light_vp * vec4(p.xyz + n * 0.03, 1.0);
  v_light = lp.xyz / lp.w * 0.5 + 0.5;
  gl_Position = u_viewproj * p;
}
