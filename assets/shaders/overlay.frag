#version 330 core
in vec2 v_uv;
in vec4 v_rgba;
uniform sampler2D u_atlas;  // single channel coverage; a white block for solid rectangles
out vec4 o_rgba;
void main() { o_rgba = vec4(v_rgba.rgb, v_rgba.a * texture(u_atlas, v_uv).r); }
