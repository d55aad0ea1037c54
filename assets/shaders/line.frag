#version 330 core
uniform vec4 u_rgba;
out vec4 o_rgba;
void main() { o_rgba = u_rgba; }
