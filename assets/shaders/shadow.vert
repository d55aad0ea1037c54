#version 330 core
// Depth-only pass from the sun.
layout(location = 0) in vec3 a_pos;
layout(location = 2) in vec4 i_m0;
layout(location = 3) in vec4 i_m1;
layout(location = 4) in vec4 i_m2;
layout(location = 5) in vec4 i_m3;
uniform mat4 u_light_vp;
void main() { gl_Position = u_light_vp * (mat4(i_m0, i_m1, i_m2, i_m3) * vec4(a_pos, 1.0)); }
