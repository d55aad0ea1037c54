#version 330 core
// The sky as a dome of directions at infinity (w = 0), generated from gl_VertexID: only the
// part of the screen above (and just below) the horizon is rasterised, where the old
// full-screen triangle depth-tested every pixel. Perspective cameras only.
uniform mat4 u_viewproj;
out vec3 v_dir;

const int kAz = 32;
const float kElev[8] = float[8](-0.12, 0.0, 0.07, 0.17, 0.35, 0.61, 0.96, 1.5707963);

vec3 Dir(int ring, int seg) {
  float e = kElev[ring], a = float(seg) * (6.2831853 / float(kAz));
  return vec3(cos(e) * cos(a), cos(e) * sin(a), sin(e));
}

void main() {
  // Six vertices per quad (ring r, segment s): two triangles, counter-clockwise seen from inside.
  int quad = gl_VertexID / 6, k = gl_VertexID - 6 * quad;
  int r = quad / kAz, s = quad - kAz * r;
  int dr[6] = int[6](0, 1, 1, 0, 1, 0);
  int ds[6] = int[6](0, 0, 1, 0, 1, 1);
  vec3 d = Dir(r + dr[k], s + ds[k]);
  v_dir = d;
  vec4 c = u_viewproj * vec4(d, 0.0);
  gl_Position = vec4(c.xy, c.w * 0.99999, c.w);  // on the far plane, in front of the clear depth
}
