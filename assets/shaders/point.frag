#version 330 core
in vec4 v_rgba;
flat in int v_shape;
out vec4 o_rgba;
void main() {
  vec2 q = gl_PointCoord * 2.0 - 1.0;
#ifdef SQUARE
  // Filled, opaque, a darker edge so that neighbouring voxels stay apart.
  float e = max(abs(q.x), abs(q.y));
  o_rgba = vec4(v_rgba.rgb * (e > 0.78 ? 0.6 : 1.0), 1.0);
#else
  float r = length(q);
  if (r > 1.0) discard;
  vec3 c = v_rgba.rgb;
  if (v_shape == 1) {         // cross
    if (min(abs(q.x - q.y), abs(q.x + q.y)) > 0.32 || r > 0.95) discard;
  } else if (v_shape == 2) {  // ring
    if (r < 0.62) discard;
    c *= r > 0.9 ? 0.4 : 1.0;
  } else {                    // disc with a dark rim
    c *= r > 0.72 ? 0.35 : 1.0;
  }
  o_rgba = vec4(c, v_rgba.a);
#endif
}
