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

// Sun visibility: one hardware-filtered (bilinear PCF) lookup; compiled out when the
// variant has no shadows (a software rasteriser would run it anyway).
float Shadow(vec3 p, vec3 n) {
#if SHADOWS
  float ndl = dot(n, u_sun_dir);
  vec4 lp = u_light_vp * vec4(p + n * 0.03, 1.0);
  vec3 c = lp.xyz / lp.w * 0.5 + 0.5;
  float bias = 0.0008 + 0.0015 * (1.0 - clamp(ndl, 0.0, 1.0));
  float s = texture(u_shadow, vec3(c.xy, c.z - bias));
  // Outside the shadow map's square: lit, fading in at its border.
  vec2 e = min(c.xy, 1.0 - c.xy);
  return mix(1.0, s, clamp(min(e.x, e.y) * 20.0, 0.0, 1.0));
#else
  return 1.0;
#endif
}

vec3 Fog(vec3 col) {
  float d = length(v_pos - u_eye) * u_fog_density;
  return mix(col, u_fog_rgb, 1.0 - exp(-d * d));
}

void main() {
  vec3 n = normalize(v_nrm);
  if (!gl_FrontFacing) n = -n;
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
    if (abs(v_local.z - 1.0) < 1e-4 && n.z > 0.9) {
      float r = length(v_local.xy);
      albedo = vec3(0.66, 0.52, 0.35) * (0.85 + 0.15 * sin(r * 40.0));
    } else {
      // One texture period around the trunk, so the pattern has no seam.
      float u = (atan(v_local.y, v_local.x) / 6.2831853 + 0.5);
      float f = texture(u_noise, vec2(u * 0.125, v_pos.z * 1.2 / 256.0 + 0.31)).r;
      albedo *= 0.55 + 0.6 * smoothstep(0.2, 0.8, f);
      shin = 6.0;
      spec = 0.02;
    }
    contact = mix(0.55, 1.0, clamp(v_pos.z / 0.9, 0.0, 1.0));
  } else if (v_mat == kWood) {
    float h = fract(v_pos.z * 2.5);
    float seam = smoothstep(0.0, 0.04, h) * smoothstep(1.0, 0.96, h);
    float grain = Noise(vec2((v_pos.x + v_pos.y) * 1.5, v_pos.z * 40.0));
    albedo *= (0.7 + 0.3 * seam) * (0.9 + 0.2 * grain);
    contact = mix(0.6, 1.0, clamp(v_pos.z / 0.8, 0.0, 1.0));
  } else if (v_mat == kConcrete) {
    vec2 q = abs(n.z) > 0.5 ? v_pos.xy : vec2(v_pos.x + v_pos.y, v_pos.z);
    float panel = Grid(q, 2.0, 1.2);
    float speck = Noise(q * 7.0);
    albedo *= (0.9 + 0.15 * speck) * (1.0 - 0.25 * panel);
    contact = mix(0.6, 1.0, clamp(v_pos.z / 0.8, 0.0, 1.0));
  } else if (v_mat == kCardboard) {
    vec3 a = abs(v_local);
    float tape = (v_local.z > 0.499 || abs(n.z) < 0.5) && a.x < 0.07 ? 1.0 : 0.0;
    if (abs(n.x) > 0.5) tape = 0.0;
    albedo = mix(albedo, vec3(0.86, 0.78, 0.62), 0.7 * tape);
    float edge = max(max(min(a.x, a.y), min(a.y, a.z)), min(a.x, a.z));
    albedo *= 1.0 - 0.25 * smoothstep(0.46, 0.5, edge);
    contact = mix(0.65, 1.0, clamp(v_pos.z / 0.6, 0.0, 1.0));
  } else if (v_mat == kPlastic) {
    spec = 0.45;
    shin = 40.0;
  } else if (v_mat == kGround) {
    vec2 p = v_pos.xy;
    // Low-frequency mottling from a few sines (cheaper than a texture tap on llvmpipe).
    float nz = sin(p.x * 0.61 + sin(p.y * 0.37)) * sin(p.y * 0.53 + sin(p.x * 0.29));
    albedo *= 0.93 + 0.1 * nz;
    float g1 = Grid(p, 1.0, 1.0), g5 = Grid(p, 5.0, 1.6);
    albedo = mix(albedo, vec3(0.80, 0.82, 0.78), max(0.28 * g1, 0.55 * g5));
    spec = 0.0;
  } else if (v_mat == kRotor) {
    float r = length(v_local.xy);
    alpha *= 0.35 + 0.65 * smoothstep(0.35, 0.98, r);
    spec = 0.3;
  }

  float ndl = max(dot(n, u_sun_dir), 0.0);
  float sh = Shadow(v_pos, n);
  vec3 amb = mix(u_ground_amb, u_sky_amb, 0.5 + 0.5 * n.z) * contact;
  vec3 H = normalize(u_sun_dir + V);
  float sp = spec * pow(max(dot(n, H), 0.0), shin) * sh;
  vec3 col = albedo * (amb + u_sun_rgb * ndl * sh) + u_sun_rgb * sp;
  o_rgba = vec4(Fog(col), alpha);
}
