#version 330 core
// Expands a line segment into a screen-space quad u_width pixels wide (core profile has no
// wide lines). Segments crossing the near plane are clipped first.
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
uniform float u_width;
void main() {
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  const float eps = 1e-3;
  if (a.w < eps && b.w < eps) return;
  if (a.w < eps) a = mix(a, b, (eps - a.w) / (b.w - a.w));
  if (b.w < eps) b = mix(b, a, (eps - b.w) / (a.w - b.w));
  vec2 sa = a.xy / a.w * u_viewport * 0.5, sb = b.xy / b.w * u_viewport * 0.5;
  vec2 d = sb - sa;
  if (dot(d, d) < 1e-8) d = vec2(1.0, 0.0);
  d = normalize(d);
  vec2 o = vec2(-d.y, d.x) * (0.5 * u_width) / (u_viewport * 0.5);
  vec2 e = d * (0.5 * u_width) / (u_viewport * 0.5);  // extend: fills the joints
  gl_Position = vec4(a.xy + (-o - e) * a.w, a.zw); EmitVertex();
  gl_Position = vec4(a.xy + (o - e) * a.w, a.zw); EmitVertex();
  gl_Position = vec4(b.xy + (-o + e) * b.w, b.zw); EmitVertex();
  gl_Position = vec4(b.xy + (o + e) * b.w, b.zw); EmitVertex();
  EndPrimitive();
}
