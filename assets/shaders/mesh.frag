#version 330 core
// Sun (with a PCF shadow map) + hemisphere ambient + Blinn specular, procedural material
// patterns, a fake ground-contact occlusion and exp^2 fog towards the horizon colour.
// The renderer compiles one variant per material (MATERIAL defined after #version) so a
// software rasteriser runs only that material's branch; without MATERIAL the per-instance
// id decides.
in vec3 v_pos;
in vec3 v_nrm;
in vec3 v_local;
in vec4 v_rgba;
flat in int v_mat;
in vec3 v_light;  // light-space position in [0,1]^3 (orthographic sun: affine, so exact)
in vec3 v_amb;
in float v_ndl;
in float v_fog;

uniform vec3 u_eye;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
uniform vec3 u_sky_amb;
uniform vec3 u_ground_amb;
uniform vec3 u_fog_rgb;
uniform float u_fog_density;
uniform mat4 u_light_vp;
uniform sampler2DShadow u_shadow;
uniform sampler2D u_noise;  // 256 x 256 random values, repeat, bilinear

#ifdef MATERIAL
const int kMat = MATERIAL;
#define v_mat kMat
#endif
#ifndef SHADOWS
#define SHADOWS 1
#endif
// Shadow receivers: the ground and the man-made surfaces. Trunks and the vehicle are lit by
// the sun's angle only (a texture lookup per pixel is the dearest thing on llvmpipe).
#if SHADOWS && defined(MATERIAL) && (MATERIAL == 1 || MATERIAL == 5)
#undef SHADOWS
#define SHADOWS 0
#endif

#ifndef FOG
#define FOG 1
#endif
// Lit per vertex (closed meshes whose faces are flat or gently curved, with no highlight
// worth a per-pixel Blinn term): trunks, matte parts, shelves, walls and pillars, boxes.
// Fog per vertex for meshes small next to the fog's scale (not walls, shelves or the ground).
#if defined(MATERIAL) && (MATERIAL == 0 || MATERIAL == 1 || MATERIAL == 2 || MATERIAL == 3 || MATERIAL == 4)
#define VERTEX_LIT 1
#else
#define VERTEX_LIT 0
#endif
#if defined(MATERIAL) && (MATERIAL == 0 || MATERIAL == 1 || MATERIAL == 4 || MATERIAL == 5 || MATERIAL == 7 || MATERIAL == 10)
#define VERTEX_FOG 1
#else
#define VERTEX_FOG 0
#endif

out vec4 o_rgba;

const int kMatte = 0, kBark = 1, kWood = 2, kConcrete = 3, kCardboard = 4, kPlastic = 5,
          kGround = 6, kGoal = 7, kUnlit = 8, kBlob = 9, kRotor = 10;

// Value noise with one cell per unit of p (a texture lookup).
float Noise(vec2 p) { return texture(u_noise, p * (1.0 / 256.0)).r; }

// Anti-aliased grid line intensity (1 on a line) for lines every `s` metres, `w` pixels wide.
float Grid(vec2 p, float s, float w) {
  vec2 q = p / s;
  vec2 fw = max(fwidth(q), vec2(1e-5));
  vec2 d = abs(fract(q - 0.5) - 0.5) / fw;
  float l = 1.0 - min(min(d.x, d.y) / w, 1.0);
  // Fade out where the lines would alias (far away / grazing).
  return l * (1.0 - smoothstep(0.15, 0.5, max(fw.x, fw.y) * w));
}

// Grid() with the screen-space derivative of p given (q = p / s, fw = fwidth(q)); k = 1/s.
float Grid2(vec2 q, vec2 fw, float w, float k) {
  vec2 d = abs(fract(q - 0.5) - 0.5) / fw;
  float l = 1.0 - min(min(d.x, d.y) / w, 1.0);
  return l * (1.0 - smoothstep(0.15, 0.5, max(fw.x, fw.y) * w));
}

// Triangle wave with period 1 in [-1, 1].
float Tri(float x) { return abs(fract(x) - 0.5) * 4.0 - 1.0; }

// Sun visibility: one hardware-filtered (bilinear PCF) lookup; compiled out when the
// variant has no shadows (a software rasteriser would run it anyway).
float Shadow(float ndl) {
#if SHADOWS
  vec3 c = v_light;
  float bias = 0.0008 + 0.0015 * (1.0 - clamp(ndl, 0.0, 1.0));
  float s = texture(u_shadow, vec3(c.xy, c.z - bias));
  return s;  // outside the map's square: its border depth (1) leaves it lit
#else
  return 1.0;
#endif
}

vec3 Fog(vec3 col) {
#if !FOG
  return col;
#elif VERTEX_FOG
  return mix(col, u_fog_rgb, v_fog);
#else
  vec3 e = v_pos - u_eye;
  return mix(col, u_fog_rgb, 1.0 - exp(-dot(e, e) * (u_fog_density * u_fog_density)));
#endif
}

void main() {
#if defined(MATERIAL) && MATERIAL == 6
  const vec3 n = vec3(0.0, 0.0, 1.0);  // the ground is flat
#elif VERTEX_LIT
  const vec3 n = vec3(0.0, 0.0, 1.0);  // unused: lit per vertex
#else
  vec3 n = normalize(v_nrm);
#endif
#if !defined(MATERIAL) || (MATERIAL != 6 && !VERTEX_LIT)
  if (!gl_FrontFacing) n = -n;
#endif
  vec3 V = normalize(u_eye - v_pos);
  vec3 albedo = v_rgba.rgb;
  float alpha = v_rgba.a;
  float spec = 0.05, shin = 12.0;
  float contact = 1.0;  // fake occlusion near the ground

  if (v_mat == kUnlit) {
    o_rgba = vec4(Fog(albedo), alpha);
    return;
  }
  if (v_mat == kBlob) {
    float r = length(v_local.xy);
    o_rgba = vec4(albedo, alpha * (1.0 - smoothstep(0.15, 1.0, r)));
    return;
  }
  if (v_mat == kGoal) {
    float fr = pow(1.0 - abs(dot(n, V)), 2.0);
    o_rgba = vec4(Fog(albedo * (0.7 + 0.9 * fr)), clamp(alpha * (0.4 + 2.2 * fr), 0.0, 0.85));
    return;
  }

  if (v_mat == kBark) {
    // Furrows from the direction around the trunk (periodic, so no seam), wandering with height.
    float f = sin(13.0 * v_local.x + 2.5 * sin(7.0 * v_local.y + 1.3 * v_pos.z));
    albedo *= 0.62 + 0.3 * f;
    albedo = mix(albedo, vec3(0.66, 0.52, 0.35), step(0.9999, v_local.z));  // the cut top
    spec = 0.0;
    contact = mix(0.55, 1.0, clamp(v_pos.z / 0.9, 0.0, 1.0));
  } else if (v_mat == kWood) {
    float h = fract(v_pos.z * 2.5);
    float seam = smoothstep(0.0, 0.04, h) * smoothstep(1.0, 0.96, h);
    // Grain: streaks along the planks that wander a little (no texture tap: see Tri).
    float grain = 0.5 + 0.5 * Tri(v_pos.z * 23.0 + 0.7 * Tri((v_pos.x + v_pos.y) * 0.37));
    albedo *= (0.7 + 0.3 * seam) * (0.9 + 0.2 * grain);
    contact = mix(0.6, 1.0, clamp(v_pos.z / 0.8, 0.0, 1.0));
  } else if (v_mat == kConcrete) {
    vec2 q = abs(v_nrm.z) > 0.5 * length(v_nrm) ? v_pos.xy : vec2(v_pos.x + v_pos.y, v_pos.z);
    float panel = Grid(q, 2.0, 1.2);
    float speck = 0.5 + 0.5 * Tri(q.x * 3.1 + 0.6 * Tri(q.y * 2.3)) * Tri(q.y * 2.9 - 0.5 * Tri(q.x * 1.7));
    albedo *= (0.93 + 0.09 * speck) * (1.0 - 0.25 * panel);
    contact = mix(0.6, 1.0, clamp(v_pos.z / 0.8, 0.0, 1.0));
  } else if (v_mat == kCardboard) {
    vec3 a = abs(v_local);
    // Tape across the top and down the y faces (mesh frame: the box is [-0.5, 0.5]^3).
    float tape = a.x < 0.07 && v_local.z > -0.499 ? 1.0 : 0.0;
    albedo = mix(albedo, vec3(0.86, 0.78, 0.62), 0.7 * tape);
    float edge = max(max(min(a.x, a.y), min(a.y, a.z)), min(a.x, a.z));
    albedo *= 1.0 - 0.25 * smoothstep(0.46, 0.5, edge);
    contact = mix(0.65, 1.0, clamp(v_pos.z / 0.6, 0.0, 1.0));
  } else if (v_mat == kPlastic) {
    spec = 0.45;
    shin = 40.0;
  } else if (v_mat == kGround) {
    vec2 p = v_pos.xy;
    // Low-frequency mottling from two crossed triangle waves (a sine costs a range reduction
    // and a polynomial per pixel on llvmpipe; a texture tap more).
    float nz = Tri(p.x * 0.097 + 0.35 * Tri(p.y * 0.068)) * Tri(p.y * 0.083 - 0.3 * Tri(p.x * 0.051));
    albedo *= 0.93 + 0.1 * nz;
    vec2 fw = max(fwidth(p), vec2(1e-5));
    float g1 = Grid2(p, fw, 1.0, 1.0), g5 = Grid2(p * 0.2, fw * 0.2, 1.6, 0.2);
    albedo = mix(albedo, vec3(0.80, 0.82, 0.78), max(0.28 * g1, 0.55 * g5));
    spec = 0.0;
  } else if (v_mat == kRotor) {
    float r = length(v_local.xy);
    alpha *= 0.35 + 0.65 * smoothstep(0.35, 0.98, r);
    spec = 0.3;
  }

#if VERTEX_LIT
  float ndl = v_ndl;
  float sh = Shadow(ndl);
  vec3 amb = v_amb * contact;
  float sp = 0.0;
#else
  float ndl = max(dot(n, u_sun_dir), 0.0);
  float sh = Shadow(ndl);
  vec3 amb = mix(u_ground_amb, u_sky_amb, 0.5 + 0.5 * n.z) * contact;
  vec3 H = normalize(u_sun_dir + V);
  float sp = spec * pow(max(dot(n, H), 0.0), shin) * sh;
#endif
  vec3 col = albedo * (amb + u_sun_rgb * ndl * sh) + u_sun_rgb * sp;
  o_rgba = vec4(Fog(col), alpha);
}
