#version 330 core
// Screen-space quads (HUD rectangles and text) in pixels from the top-left.
layout(location = 0) in vec2 a_px;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_rgba;
uniform vec2 u_screen;
out vec2 v_uv;
out vec4 v_rgba;
void main() {
  gl_Position = vec4(a_px.x / u_screen.x * 2.0 - 1.0, 1.0 - a_px.y / u_screen.y * 2.0, 0.0, 1.0);
  v_uv = a_uv;
  v_rgba = a_rgba;
}
