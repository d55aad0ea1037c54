#include "engine/render/scene_builder.h"

#include "engine/angles.h"
#include "engine/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <unordered_map>
#include <cmath>
#include <cstdio>
#include <iterator>

namespace skystop::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Eigen::Vector3f;
using Eigen::Vector4f;

Eigen::Matrix4f Translate(const Vector3f& t) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 1>(0, 3) = t;
  return m;
}
Eigen::Matrix4f Scale(const Vector3f& s) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 0) = s.x();
  m(1, 1) = s.y();
  m(2, 2) = s.z();
  return m;
}
Eigen::Matrix4f RotZ(float a) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisf(a, Vector3f::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4f FromRot(const Eigen::Matrix3f& r) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<3, 3>(0, 0) = r;
  return m;
}


double Heading(const Eigen::Quaterniond& q_WB) {
  const Eigen::Vector3d x = q_WB * Eigen::Vector3d::UnitX();
  if (std::hypot(x.x(), x.y()) < 1e-9) return 0.0;
  return std::atan2(x.y(), x.x());
}


/// Low cost green, middle yellow, high red.
Vector4f CostColour(double u, float alpha = 1.0f) {
  u = std::clamp(u, 0.0, 1.0);
  const float f = static_cast<float>(u);
  if (f < 0.5f) return Vector4f(0.15f + 1.6f * f, 0.85f, 0.2f, alpha);
  return Vector4f(0.95f, 0.85f - 1.4f * (f - 0.5f), 0.15f, alpha);
}

Vector4f HeightColour(float z) {
  const float u = std::clamp(z / 4.0f, 0.0f, 1.0f);
  return Vector4f(0.2f + 0.6f * u, 0.35f + 0.3f * (1 - std::abs(2 * u - 1)), 0.9f - 0.6f * u, 1.0f);
}

Camera FollowCamera(const Eigen::Vector3d& focus_W, double yaw, bool close = false) {
  const Vector3f p = focus_W.cast<float>();
  const Vector3f fwd(static_cast<float>(std::cos(yaw)), static_cast<float>(std::sin(yaw)), 0.0f);
  Camera c;
  const float back = close ? 0.7f : 1.25f, up = close ? 0.3f : 0.5f;
  c.eye = p - back * fwd + Vector3f(0, 0, up);
  c.target = p + 1.6f * fwd + Vector3f(0, 0, -0.05f);
  c.up = Vector3f::UnitZ();
  c.fovy = static_cast<float>(65.0 * kPi / 180.0);
  c.znear = 0.05f;
  c.zfar = 300.0f;
  return c;
}

void Circle(const Vector3f& c, float r, const Vector4f& rgba, float width, uint8_t layers,
            std::vector<Polyline>* out) {
  Polyline l;
  l.rgba = rgba;
  l.width_px = width;
  l.layers = layers;
  for (int i = 0; i <= 64; ++i) {
    const float a = static_cast<float>(2 * kPi * i / 64);
    l.points_W.push_back(c + r * Vector3f(std::cos(a), std::sin(a), 0));
  }
  out->push_back(std::move(l));
}

void AddObstacles(const World& w, bool map_view, Scene* s) {
  for (const Obstacle& o : w.obstacles) {
    Instance in;
    // Ceilings would hide the arena from above and shade all of it: main view only, and
    // neither they nor the walls cast sun shadows (an indoor arena stays readable).
    const bool ceiling = o.tag == "ceiling" || o.tag == "roof";
    if (ceiling && map_view) continue;
    if (ceiling) in.layers = kLayerMain;
    if (ceiling || o.tag == "wall") in.cast_shadow = false;
    const Vector3f c = o.origin_W.cast<float>();
    switch (o.type) {
      case Obstacle::Type::kCylinder:
        in.mesh = kMeshCylinder;
        in.model_W = Translate(c) * Scale(Vector3f(static_cast<float>(o.radius),
                                                   static_cast<float>(o.radius),
                                                   static_cast<float>(o.height)));
        if (o.tag == "trunk" || o.tag == "tree") {
          in.material = Material::kBark;
          in.rgba = Vector4f(0.45f, 0.31f, 0.20f, 1);
        } else if (o.tag == "pillar" || o.tag == "wall") {
          in.material = Material::kConcrete;
          in.rgba = Vector4f(0.70f, 0.69f, 0.66f, 1);
        } else {
          in.material = Material::kMatte;
          in.rgba = Vector4f(0.50f, 0.56f, 0.64f, 1);
        }
        break;
      case Obstacle::Type::kBox:
        in.mesh = kMeshCube;
        in.model_W = Translate(c) * RotZ(static_cast<float>(o.yaw)) * Scale(o.size.cast<float>());
        if (o.tag == "shelf" || o.tag == "rack" || o.tag == "collapsed") {
          in.material = Material::kWood;
          in.rgba = Vector4f(0.66f, 0.48f, 0.30f, 1);
        } else if (o.tag == "wall" || ceiling) {
          in.material = Material::kConcrete;
          in.rgba = Vector4f(0.74f, 0.73f, 0.70f, 1);
        } else if (o.tag == "pillar") {
          in.material = Material::kConcrete;
          in.rgba = Vector4f(0.62f, 0.62f, 0.64f, 1);
        } else if (o.tag == "box" || o.tag == "crate") {
          in.material = Material::kCardboard;
          in.rgba = Vector4f(0.78f, 0.62f, 0.40f, 1);
        } else {
          in.material = Material::kMatte;
          in.rgba = Vector4f(0.52f, 0.56f, 0.62f, 1);
        }
        break;
      case Obstacle::Type::kSphere:
        in.mesh = kMeshSphere;
        in.model_W = Translate(c) * Scale(Vector3f::Constant(static_cast<float>(o.radius)));
        in.material = o.tag == "rock" ? Material::kConcrete : Material::kMatte;
        in.rgba = Vector4f(0.55f, 0.58f, 0.52f, 1);
        break;
    }
    s->instances.push_back(in);
  }
}

void AddVehicle(const FrameInput& in, Scene* s) {
  const Eigen::Matrix4f T_WB =
      Translate(in.p_W.cast<float>()) * FromRot(in.q_WB.toRotationMatrix().cast<float>());
  const float L = static_cast<float>(in.arm_length);
  const float R = static_cast<float>(in.rotor_radius);
  const float k = L / 0.09f;  // body parts scale with the frame size
  // The vehicle casts no shadow-map shadow (it is a few texels; the blob below is its cue,
  // and a static shadow map can be reused across frames).
  auto part = [&](int mesh, const Eigen::Matrix4f& T_B, const Vector4f& rgba, Material m,
                  bool shadow = false) {
    Instance i;
    i.mesh = mesh;
    i.model_W = T_WB * T_B;
    i.rgba = rgba;
    i.material = m;
    i.cast_shadow = shadow;
    i.layers = kLayerMain;
    s->instances.push_back(i);
  };
  const Vector4f carbon(0.12f, 0.12f, 0.13f, 1), red(0.85f, 0.18f, 0.12f, 1);
  part(kMeshCube, Scale(k * Vector3f(0.085f, 0.055f, 0.03f)), carbon, Material::kPlastic);
  part(kMeshCube, Translate(k * Vector3f(0.0f, 0, 0.02f)) * Scale(k * Vector3f(0.06f, 0.04f, 0.012f)),
       Vector4f(0.25f, 0.27f, 0.30f, 1), Material::kPlastic);
  part(kMeshCube, Translate(k * Vector3f(0.048f, 0, 0.0f)) * Scale(k * Vector3f(0.016f, 0.03f, 0.02f)),
       Vector4f(0.95f, 0.55f, 0.10f, 1), Material::kPlastic);
  for (int r = 0; r < 4; ++r) {
    // Rotor r sits at body angle 45 + 90 r degrees (0: front-left, counter-clockwise).
    const float a = static_cast<float>((45.0 + 90.0 * r) * kPi / 180.0);
    const Vector3f dir(std::cos(a), std::sin(a), 0);
    const bool front = r == 0 || r == 3;
    part(kMeshCube, Translate(0.5f * L * dir) * RotZ(a) * Scale(Vector3f(L, 0.012f * k, 0.008f * k)),
         front ? red : carbon, Material::kPlastic);
    const Vector3f m = L * dir;
    part(kMeshCylinder, Translate(m + Vector3f(0, 0, -0.008f * k)) *
                            Scale(Vector3f(0.011f * k, 0.011f * k, 0.024f * k)),
         Vector4f(0.55f, 0.56f, 0.58f, 1), Material::kPlastic);
    const float spin = static_cast<float>(in.rotor_angle[r]);
    part(kMeshCube, Translate(m + Vector3f(0, 0, 0.018f * k)) * RotZ(spin) *
                        Scale(Vector3f(2 * R * 0.96f, 0.011f * k, 0.0025f)),
         Vector4f(0.08f, 0.08f, 0.09f, 1), Material::kPlastic);
    part(kMeshDisc, Translate(m + Vector3f(0, 0, 0.0195f * k)) * Scale(Vector3f(R, R, 1)),
         Vector4f(0.80f, 0.84f, 0.90f, 0.32f), Material::kRotor, false);
  }
  // Blob contact shadow under the vehicle: a depth cue that works at any shadow-map scale.
  const float h = static_cast<float>(std::max(0.0, in.p_W.z()));
  Instance blob;
  blob.mesh = kMeshDisc;
  const float br = (L + R) * (1.1f + 0.15f * h);
  blob.model_W = Translate(Vector3f(static_cast<float>(in.p_W.x()), static_cast<float>(in.p_W.y()), 0.004f)) *
                 Scale(Vector3f(br, br, 1));
  blob.rgba = Vector4f(0, 0, 0, std::clamp(0.6f / (1.0f + 0.35f * h), 0.08f, 0.6f));
  blob.material = Material::kBlob;
  blob.cast_shadow = false;
  blob.layers = kLayerMain;
  s->instances.push_back(blob);

  // Minimap marker: a disc and a heading tick.
  const double yaw = Heading(in.q_WB);
  const Vector3f p = in.p_W.cast<float>();
  Point mk;
  mk.p_W = p + Vector3f(0, 0, 0.5f);
  mk.rgba = Vector4f(1.0f, 0.85f, 0.15f, 1);
  mk.size_m = 1.0f;
  mk.layers = kLayerMinimap;
  s->points.push_back(mk);
  Polyline tick;
  tick.points_W = {mk.p_W, mk.p_W + 2.2f * Vector3f(static_cast<float>(std::cos(yaw)),
                                                    static_cast<float>(std::sin(yaw)), 0)};
  tick.rgba = mk.rgba;
  tick.width_px = 3;
  tick.depth_test = false;
  tick.layers = kLayerMinimap;
  s->lines.push_back(tick);
}

/// The safety overlay's colours: one visual language for the game, the video and the legend.
namespace palette {
const Vector4f kStopPath(0.1f, 0.9f, 1.0f, 1);     ///< the stop trajectory and its escape point
const Vector4f kQueried(1.0f, 0.45f, 0.05f, 1);    ///< obstacle points the monitor weighs
const Vector4f kCollides(0.95f, 0.1f, 0.1f, 1);    ///< a candidate whose trajectory collides
const Vector4f kInfeasible(0.95f, 0.3f, 0.55f, 1); ///< a candidate too hard to fly
const Vector4f kAccept(0.2f, 1.0f, 0.35f, 1);      ///< held: a push that returns control
const Vector4f kRefuse(0.95f, 0.25f, 0.2f, 1);     ///< held: a push that is refused
const Vector4f kTrack(1.0f, 0.9f, 0.3f, 0.9f);     ///< the flown track
const Vector4f kGoal(0.3f, 1.0f, 0.5f, 0.9f);      ///< the goal's ring and pole
const Vector4f kStart(0.3f, 0.6f, 1.0f, 0.9f);     ///< the start's ring
const Vector4f kBounds(1.0f, 0.75f, 0.2f, 0.8f);   ///< the arena's bounds
const Vector4f kMarker(1.0f, 0.85f, 0.15f, 1);     ///< the vehicle seen from above
const Vector4f kHit(1.0f, 0.12f, 0.1f, 1);         ///< the collision's ring and cross
const Vector4f kMinimapEdge(0.95f, 0.95f, 0.95f, 0.9f);
}  // namespace palette

/// While held, observed voxels this near the vehicle are not drawn (m): the vehicle and its
/// arrows (0.8 m long) stay in sight (a stop holds 1-1.5 m short of what it saw; the true
/// obstacle is still drawn). (Voxels are opaque sprites, drawn without blending: a
/// fade would need a sorted blended pass; leaving them out is the clear picture.)
constexpr float kHoldClear = 1.5f;

/// How long the escape candidates stay after a plan (s), fading out.
constexpr double kCandidateFade = 1.0;
/// Queried obstacle points are drawn this near the vehicle only (m), and none of the floor's.
constexpr float kQueriedNear = 2.5f;

/// Held: arrows of the pushes the hand-back rule accepts (green) around the vehicle, short
/// red ticks where it refuses.
void AddHoldArrows(const FrameInput& in, Scene* s) {
  const Vector3f vp = in.p_W.cast<float>();
  const size_t k = in.guidance.accepted.size();
  for (size_t i = 0; i < k; ++i) {
    const float a = static_cast<float>(2 * kPi * static_cast<double>(i) / static_cast<double>(k));
    const Vector3f u(std::cos(a), std::sin(a), 0), side(-u.y(), u.x(), 0);
    Polyline l;
    l.layers = kLayerMain;
    if (in.guidance.accepted[i]) {
      const Vector3f tip = vp + 0.8f * u;
      l.points_W = {vp + 0.3f * u, tip, tip - 0.12f * u + 0.07f * side, tip, tip - 0.12f * u - 0.07f * side};
      l.rgba = palette::kAccept;
      l.width_px = 4;
    } else {
      l.points_W = {vp + 0.35f * u, vp + 0.5f * u};
      l.rgba = palette::kRefuse;
      l.width_px = 3;
    }
    s->lines.push_back(std::move(l));
  }
}

void AddSafety(const FrameInput& in, const Camera& cam, Scene* s) {
  const safety::Diagnostics& d = *in.diag;
  const bool stopping = in.state != safety::SupervisorState::kMonitoring;
  const Vector3f vp = in.p_W.cast<float>();
  // Never a marker at the camera (it would fill the picture).
  auto visible = [&](const Vector3f& p) { return cam.ortho || (p - cam.eye).squaredNorm() > 0.5f * 0.5f; };
  const float floor_z = 1.5f * static_cast<float>(in.voxel_size);
  for (const auto& q : d.queried_W) {
    const Vector3f p = q.cast<float>();
    if (p.z() < floor_z || (p - vp).squaredNorm() > kQueriedNear * kQueriedNear || !visible(p)) continue;
    Point m;
    m.p_W = p;
    m.rgba = palette::kQueried;
    m.size_m = 0.05f;
    s->points.push_back(m);
  }
  // The plan's candidates: small, fading within a second of the plan, gone at hand-back.
  const double age = std::isfinite(in.plan_age_s) ? in.plan_age_s : kCandidateFade;
  const float fade = stopping ? static_cast<float>(std::clamp(1.0 - age / kCandidateFade, 0.0, 1.0)) : 0.0f;
  if (fade > 0.0f && !d.grid_W.empty()) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t i = 0; i < d.grid_cost.size(); ++i) {
      if (!std::isfinite(d.grid_cost[i])) continue;
      lo = std::min(lo, d.grid_cost[i]);
      hi = std::max(hi, d.grid_cost[i]);
    }
    for (size_t i = 0; i < d.grid_W.size(); ++i) {
      Point p;
      p.p_W = d.grid_W[i].cast<float>();
      if (!visible(p.p_W)) continue;
      const double c = i < d.grid_cost.size() ? d.grid_cost[i] : hi;
      p.rgba = CostColour(hi > lo ? (c - lo) / (hi - lo) : 0.0, 0.5f * fade);
      p.size_m = 0.02f;
      s->points.push_back(p);
    }
  }
  const size_t n = d.sampled_W.size();
  for (size_t i = 0; fade > 0.0f && i < n; ++i) {
    Point p;
    p.p_W = d.sampled_W[i].cast<float>();
    const int v = i < d.sampled_verdict.size() ? d.sampled_verdict[i] : 0;
    if (v == 1 || !visible(p.p_W)) continue;  // the chosen one is drawn with the stop path
    const double u = n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
    if (v == 2 || v == 3) {
      p.rgba = v == 3 ? palette::kCollides : palette::kInfeasible;
      p.size_m = 0.05f;
      p.shape = PointShape::kCross;
    } else {
      p.rgba = CostColour(u);
      p.size_m = 0.03f;
    }
    p.rgba.w() *= fade;
    s->points.push_back(p);
  }
  // The stop trajectory and its escape point stand out until control is returned.
  if (stopping && d.stop_path_W.size() >= 2) {
    Polyline l;
    for (const auto& q : d.stop_path_W) l.points_W.push_back(q.cast<float>());
    l.rgba = palette::kStopPath;
    l.width_px = 5;
    s->lines.push_back(l);
    Point end;
    end.p_W = l.points_W.back();
    end.rgba = palette::kStopPath;
    end.size_m = 0.22f;
    end.shape = PointShape::kRing;
    s->points.push_back(end);
    Point dot = end;
    dot.size_m = 0.08f;
    dot.shape = PointShape::kDisc;
    s->points.push_back(dot);
  }
  AddHoldArrows(in, s);
}

const char* const kDirectionWords[8] = {"forward", "forward-left", "left", "back-left",
                                        "back", "back-right", "right", "forward-right"};

/// Which of kDirectionWords a push at world yaw `a` is for a vehicle heading `yaw`.
int DirectionIndex(double a, double yaw) {
  const double rel = WrapAngle(a - yaw);  // + : to the left
  const int i = static_cast<int>(std::lround(rel / (kPi / 4)));
  return (i % 8 + 8) % 8;
}

/// The accepted pushes in words, in the order forward, forward-left, ... ("" when none).
std::string AcceptedWords(const Guidance& g) {
  const size_t n = g.accepted.size();
  bool any[8] = {};
  for (size_t i = 0; i < n; ++i)
    if (g.accepted[i]) any[DirectionIndex(2 * kPi * static_cast<double>(i) / static_cast<double>(n), g.yaw)] = true;
  std::string out;
  for (int j = 0; j < 8; ++j)
    if (any[j]) out += (out.empty() ? "" : ", ") + std::string(kDirectionWords[j]);
  return out;
}

std::string RefusalWords(const safety::HandBackVerdict& v) {
  char buf[160];
  switch (v.reason) {
    case safety::Refusal::kCStop:
      std::snprintf(buf, sizeof buf, "that way closes on an obstacle %.1f m off", v.distance);
      return buf;
    case safety::Refusal::kAlwaysStop:
      std::snprintf(buf, sizeof buf, "an obstacle %.1f m off that way, inside the always-stop distance", v.distance);
      return buf;
    case safety::Refusal::kPath:
      std::snprintf(buf, sizeof buf, "the vehicle would clip an obstacle %.1f m off that way", v.distance);
      return buf;
    case safety::Refusal::kAhead:
      std::snprintf(buf, sizeof buf, "that way an obstacle %.1f m off would stop you again at once", v.distance);
      return buf;
    case safety::Refusal::kNotNeutral: return "release the sticks first";
    case safety::Refusal::kNone: break;
  }
  return "";
}

/// What the trainee would call the true obstacle nearest `p_W` ("a tree", "a wall", ...).
std::string ObstacleWords(const World* w, const Eigen::Vector3d& p_W) {
  if (!w || !p_W.allFinite()) return "an obstacle";
  const Obstacle* best = nullptr;
  double d = 0.3;  // the observed point lies within a cell or two of the surface it saw
  for (const Obstacle& o : w->obstacles) {
    const double sd = std::abs(o.SignedDistance(p_W));
    if (sd < d) d = sd, best = &o;
  }
  if (!best) return p_W.z() < kFloorPointMaxZ ? "the ground" : "an obstacle";
  const std::string& tag = best->tag;
  if (tag == "trunk") return "a tree";
  if (tag == "shelf" || tag == "wall" || tag == "pillar" || tag == "box" || tag == "ceiling") return "a " + tag;
  if (tag == "collapsed") return "a fallen shelf";
  return best->type == Obstacle::Type::kCylinder ? "a pillar" : best->type == Obstacle::Type::kSphere ? "a ball" : "an obstacle";
}

/// The accepted pushes nearest the direction the trainee pushed (that of the point that
/// refused it), and the next word over: "left or back-left"; "" when none is accepted.
std::string NearestAcceptedWords(const Guidance& g, double want_yaw) {
  const size_t n = g.accepted.size();
  double best = 1e9;
  for (size_t i = 0; i < n; ++i)
    if (g.accepted[i]) best = std::min(best, std::abs(WrapAngle(2 * kPi * static_cast<double>(i) / static_cast<double>(n) - want_yaw)));
  if (best > 1e8) return "";
  std::string out;
  int last = -1;
  for (size_t i = 0; i < n; ++i) {
    const double a = 2 * kPi * static_cast<double>(i) / static_cast<double>(n);
    if (!g.accepted[i] || std::abs(WrapAngle(a - want_yaw)) > best + kPi / 4 + 1e-9) continue;
    const int k = DirectionIndex(a, g.yaw);
    if (k == last || out.find(kDirectionWords[k]) != std::string::npos) continue;
    out += (out.empty() ? "" : " or ") + std::string(kDirectionWords[k]);
    last = k;
  }
  return out;
}

/// "ahead", "to the left", ...: where p_W lies from the vehicle, in the trainee's frame.
std::string WhereWords(const FrameInput& in, const Eigen::Vector3d& p_W) {
  static const char* const kWhere[8] = {"ahead", "ahead-left", "to the left", "behind-left",
                                        "behind", "behind-right", "to the right", "ahead-right"};
  const Eigen::Vector3d r = p_W - in.p_W;
  if (r.head<2>().norm() < 0.5 * std::abs(r.z())) return r.z() < 0 ? "below" : "above";
  return kWhere[DirectionIndex(std::atan2(r.y(), r.x()), in.guidance.yaw)];
}

/// After kCoachAfter s held with a refused push: the hint in plain words, naming what blocks
/// the way and the accepted way nearest the one pushed.
constexpr double kCoachAfter = 3.0;  // s
void Coach(const FrameInput& in, GuidanceText* t) {
  const Guidance& g = in.guidance;
  const Eigen::Vector3d p = g.last.point_W;
  char buf[200];
  const double want = p.allFinite() ? std::atan2(p.y() - in.p_W.y(), p.x() - in.p_W.x()) : g.yaw;
  const std::string way = NearestAcceptedWords(g, want);
  const std::string what = ObstacleWords(in.world, p);
  const double dist = p.allFinite() ? (p - in.p_W).norm() : g.last.distance;
  if (way.empty())
    std::snprintf(buf, sizeof buf, "%s %.1f m %s: no way is clear here; yaw to look around", what.c_str(), dist,
                  p.allFinite() ? WhereWords(in, p).c_str() : "off");
  else
    std::snprintf(buf, sizeof buf, "%s %.1f m %s: push %s to fly on", what.c_str(), dist,
                  p.allFinite() ? WhereWords(in, p).c_str() : "off", way.c_str());
  t->headline = buf;
  if (!t->headline.empty()) t->headline[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(t->headline[0])));
}

}  // namespace

GuidanceText DescribeGuidance(const FrameInput& in) {
  GuidanceText t;
  char buf[200];
  const Guidance& g = in.guidance;
  if (!in.has_safety) {
    if (in.safety_mode == "off") {
      t.headline = "SAFETY OFF";
      t.detail = "nothing will stop you: a collision ends the flight";
      t.level = GuidanceText::kWarning;
    }
    return t;
  }
  const size_t clear = static_cast<size_t>(std::count(g.accepted.begin(), g.accepted.end(), 1));
  const std::string words = AcceptedWords(g);
  switch (g.phase) {
    case safety::Phase::kStopping:
      t.headline = "SAFETY STOP: release the sticks";
      t.detail = "the safety net has control and brings you to a safe stop";
      t.level = GuidanceText::kWarning;
      return t;
    case safety::Phase::kAwaitNeutral:
      std::snprintf(buf, sizeof buf, "HELD %.1f s: release the sticks", g.held_s);
      t.headline = buf;
      t.detail = "centre the sticks, then push where an arrow is green";
      t.level = GuidanceText::kHeld;
      return t;
    case safety::Phase::kNeutralHold:
    case safety::Phase::kRefused:
      if (g.phase == safety::Phase::kRefused) {
        std::snprintf(buf, sizeof buf, "REFUSED (held %.1f s): %s", g.held_s, RefusalWords(g.last).c_str());
      } else {
        std::snprintf(buf, sizeof buf, "HELD %.1f s: push toward a green arrow to fly on", g.held_s);
      }
      t.headline = buf;
      if (clear == 0)
        t.detail = "no way is clear at full stick here: yaw to look around (yaw is free)";
      else
        t.detail = "accepted: " + words + " (yaw is free)";
      // The figures behind a refusal are for the detail line, not the trainee's headline.
      if (g.phase == safety::Phase::kRefused && g.last.reason == safety::Refusal::kCStop) {
        std::snprintf(buf, sizeof buf, "  [C_stop %.2f < beta %.2f]", g.last.c_stop, g.beta);
        t.detail += buf;
      }
      if (g.phase == safety::Phase::kRefused && g.held_s >= kCoachAfter) Coach(in, &t);
      t.level = g.phase == safety::Phase::kRefused ? GuidanceText::kWarning : GuidanceText::kHeld;
      return t;
    case safety::Phase::kHandBack:
    case safety::Phase::kFree:
      if (std::isfinite(g.since_handback_s) && g.since_handback_s < 2.0) {
        t.headline = "control returned";
        t.level = GuidanceText::kGood;
      }
      return t;
  }
  return t;
}

namespace {

Vector4f GuidanceColour(GuidanceText::Level l) {
  switch (l) {
    case GuidanceText::kWarning: return Vector4f(1.0f, 0.35f, 0.3f, 1);
    case GuidanceText::kHeld: return Vector4f(1.0f, 0.8f, 0.3f, 1);
    case GuidanceText::kGood: return Vector4f(0.45f, 1.0f, 0.5f, 1);
    case GuidanceText::kNone: break;
  }
  return Vector4f(0.96f, 0.97f, 0.98f, 1);
}

/// Text width estimate for the HUD's font (its glyphs average about half an em).
float TextWidth(const std::string& t, float size_px) { return 0.52f * size_px * static_cast<float>(t.size()); }

/// The guidance banner, centred in the lower third, over a dark panel.
void AddGuidanceBanner(const GuidanceText& g, const SceneOptions& o, float k, Scene* s) {
  if (g.headline.empty()) return;
  const float fs = 24.0f * k, fd = 17.0f * k, pad = 10.0f * k;
  const float w = std::max(TextWidth(g.headline, fs), TextWidth(g.detail, fd)) + 2 * pad;
  const float h = 1.3f * fs + (g.detail.empty() ? 0.0f : 1.35f * fd) + pad;
  const float x = 0.5f * (static_cast<float>(o.width) - w), y = 0.70f * static_cast<float>(o.height);
  s->rects.push_back(Rect{x, y, w, h, Vector4f(0.05f, 0.06f, 0.08f, 0.72f)});
  Text t;
  t.text = g.headline;
  t.size_px = fs;
  t.x = 0.5f * (static_cast<float>(o.width) - TextWidth(g.headline, fs));
  t.y = y + 0.4f * pad;
  t.rgba = GuidanceColour(g.level);
  s->texts.push_back(t);
  if (g.detail.empty()) return;
  Text d;
  d.text = g.detail;
  d.size_px = fd;
  d.x = 0.5f * (static_cast<float>(o.width) - TextWidth(g.detail, fd));
  d.y = y + 0.4f * pad + 1.3f * fs;
  d.rgba = Vector4f(0.96f, 0.97f, 0.98f, 1);
  s->texts.push_back(d);
}

/// While held: a stick seen from above (forward up), a green spoke for every push the
/// hand-back rule accepts, a red dot where it refuses.
void AddStickPicture(const FrameInput& in, const SceneOptions& o, float k, Scene* s) {
  const Guidance& g = in.guidance;
  if (g.accepted.empty()) return;
  const float r = 58.0f * k, m = 12.0f * k, dot = 6.0f * k;
  const float cx = static_cast<float>(o.width) - m - r - 8 * k, cy = static_cast<float>(o.height) - m - r - 22 * k;
  s->rects.push_back(Rect{cx - r - 8 * k, cy - r - 8 * k, 2 * r + 16 * k, 2 * r + 16 * k + 22 * k,
                          Vector4f(0.05f, 0.06f, 0.08f, 0.72f)});
  s->rects.push_back(Rect{cx - dot, cy - dot, 2 * dot, 2 * dot, Vector4f(0.9f, 0.9f, 0.9f, 1)});
  const size_t n = g.accepted.size();
  for (size_t i = 0; i < n; ++i) {
    const double a = 2 * kPi * static_cast<double>(i) / static_cast<double>(n) - g.yaw;  // body frame
    // Body forward is screen up, body left is screen left.
    const float ux = static_cast<float>(-std::sin(a)), uy = static_cast<float>(-std::cos(a));
    if (g.accepted[i]) {
      for (int j = 1; j <= 4; ++j) {
        const float f = r * (0.25f + 0.19f * static_cast<float>(j));
        s->rects.push_back(Rect{cx + f * ux - 0.5f * dot, cy + f * uy - 0.5f * dot, dot, dot, palette::kAccept});
      }
    } else {
      s->rects.push_back(Rect{cx + r * ux - 0.4f * dot, cy + r * uy - 0.4f * dot, 0.8f * dot, 0.8f * dot, palette::kRefuse});
    }
  }
  Text t;
  t.text = "stick: push green";
  t.size_px = 15.0f * k;
  t.x = cx - 0.5f * TextWidth(t.text, t.size_px);
  t.y = cy + r + 6 * k;
  t.rgba = Vector4f(0.96f, 0.97f, 0.98f, 1);
  s->texts.push_back(t);
}

/// The box a text takes on screen (the width estimated as TextWidth does), with a margin.
Rect TextBox(const Text& t, float pad) {
  return Rect{t.x - pad, t.y - pad, TextWidth(t.text, t.size_px) * 1.1f + 2 * pad, 1.3f * t.size_px + 2 * pad, {}};
}

bool Overlap(const Rect& a, const Rect& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

/// The legend of everything the view draws (one swatch in each symbol's colour). It is laid
/// out last, where it covers no text, not the minimap and not the vehicle: at the right edge under the
/// minimap if there is room, else lower, else at the left edge, in two columns or smaller
/// if it must; not at all when no place is free (a small window behind a result screen).
void AddLegend(const FrameInput& in, const SceneOptions& o, float k, Scene* s) {
  struct Entry {
    Vector4f rgba;
    const char* text;
  };
  const Entry entries[] = {
      {palette::kStopPath, "stop trajectory, ring: its escape point"},
      {CostColour(0.0), "escape candidates, green best, red worst"},
      {palette::kCollides, "x: candidate rejected, would collide"},
      {palette::kInfeasible, "x: candidate rejected, too hard to fly"},
      {palette::kQueried, "obstacle points the monitor weighs"},
      {HeightColour(1.0f), "observed map (colour: height)"},
      {palette::kTrack, "your track"},
      {palette::kAccept, "held: a push here returns control"},
      {palette::kRefuse, "held: a push here is refused"},
      {palette::kGoal, "goal: green sphere, its ring and pole"},
      {palette::kStart, "start: blue ring"},
      {palette::kBounds, "arena bounds"},
      {palette::kMarker, "you from above: disc and heading line"},
      {Vector4f(0.05f, 0.05f, 0.05f, 1), "dark disc under you: your shadow"},
      {palette::kHit, "ring and cross: where you hit"},
      {palette::kMinimapEdge, "minimap (top right): north up"},
  };
  // What the legend must not cover.
  std::vector<Rect> keep_out;
  for (const Text& t : s->texts) keep_out.push_back(TextBox(t, 4.0f * k));
  if (s->minimap.enabled) {
    const Rect& r = s->minimap.rect;
    keep_out.push_back(Rect{r.x - 4 * k, r.y - 4 * k, r.w + 8 * k, r.h + 8 * k, {}});
  }
  if (s->scale_bar.w > 0) keep_out.push_back(s->scale_bar);
  const float W = static_cast<float>(o.width), H = static_cast<float>(o.height);
  Eigen::Vector2f vpx;  // nor the vehicle itself
  if (in.world && ProjectToPixel(s->camera, o.width, o.height, in.p_W.cast<float>(), &vpx))
    keep_out.push_back(Rect{vpx.x() - 0.1f * H, vpx.y() - 0.1f * H, 0.2f * H, 0.2f * H, {}});
  const size_t count = std::size(entries);
  // Full size in one column or two, then smaller.
  for (const auto& [scale, cols] : {std::pair<float, size_t>{1.0f, 1}, {1.0f, 2}, {0.8f, 1}, {0.8f, 2}, {0.65f, 2}}) {
    const float fs = 15.0f * k * scale, lh = 1.35f * fs, m = 12.0f * k, sw = 0.7f * fs;
    float widest = TextWidth("LEGEND (L hides)", fs);
    for (const Entry& e : entries) widest = std::max(widest, TextWidth(e.text, fs));
    const float col_w = 1.1f * widest + sw + 2 * m;
    const size_t rows = (count + cols - 1) / cols;
    const float w = static_cast<float>(cols) * col_w + m, h = static_cast<float>(rows + 1) * lh + m;
    const float top = s->minimap.enabled ? s->minimap.rect.y + s->minimap.rect.h + 10 * k : m;
    Rect box{0, 0, w, h, Vector4f(0.05f, 0.06f, 0.08f, 0.72f)};
    bool found = false;
    for (const float x : {W - m - w, m}) {
      for (float y = x > m ? top : m; y + h <= H - m && !found; y += 0.5f * lh) {
        box.x = x;
        box.y = y;
        found = std::none_of(keep_out.begin(), keep_out.end(), [&](const Rect& r) { return Overlap(box, r); });
      }
      if (found) break;
    }
    if (!found) continue;
    s->legend_box = box;
    s->rects.push_back(box);
    Text title;
    title.text = "LEGEND (L hides)";
    title.size_px = fs;
    title.x = box.x + m;
    title.y = box.y + 0.5f * m;
    s->texts.push_back(title);
    for (size_t i = 0; i < count; ++i) {
      const float cx = box.x + static_cast<float>(i / rows) * col_w;
      const float ly = box.y + 0.5f * m + lh * static_cast<float>(i % rows + 1);
      Vector4f c = entries[i].rgba;
      c.w() = 1.0f;
      s->rects.push_back(Rect{cx + m, ly + 0.5f * (lh - sw) - 0.1f * fs, sw, sw, c});
      Text t;
      t.text = entries[i].text;
      t.size_px = fs;
      t.x = cx + 2 * m + sw;
      t.y = ly;
      s->texts.push_back(t);
    }
    return;
  }
}

/// The top camera's scale bar at the bottom centre: a bar of a round number of metres
/// (0.5, 1, 2, 5, ...; about a sixth of the width at most), sized from the camera's
/// projection (an orthographic view 2 * ortho_half_height metres tall), and its length named.
void AddScaleBar(const Camera& cam, const SceneOptions& o, float k, Scene* s) {
  const float W = static_cast<float>(o.width), H = static_cast<float>(o.height);
  const float px_per_m = H / (2.0f * cam.ortho_half_height);
  float metres = 0.5f;
  for (const float c : {1.0f, 2.0f, 5.0f, 10.0f, 20.0f, 50.0f, 100.0f})
    if (c * px_per_m <= W / 6.0f) metres = c;
  const float len = metres * px_per_m, bh = std::max(2.0f, 4.0f * k), fs = 17.0f * k, m = 12.0f * k;
  const float x = std::round(0.5f * (W - len)), y = std::round(H - m - 2 * bh);
  char label[32];
  std::snprintf(label, sizeof label, metres < 1 ? "%.1f m" : "%.0f m", metres);
  const float tw = TextWidth(label, fs);
  s->rects.push_back(Rect{x - m, y - 1.4f * fs - 0.5f * m, len + 2 * m, 1.4f * fs + 2 * bh + m,
                          Vector4f(0.05f, 0.06f, 0.08f, 0.55f)});
  const Vector4f white(0.96f, 0.97f, 0.98f, 1);
  s->scale_bar = Rect{x, y, len, bh, white};
  s->scale_bar_m = metres;
  s->rects.push_back(s->scale_bar);
  s->rects.push_back(Rect{x, y - bh, std::max(1.0f, k), 2 * bh, white});        // end ticks
  s->rects.push_back(Rect{x + len - std::max(1.0f, k), y - bh, std::max(1.0f, k), 2 * bh, white});
  Text t;
  t.text = label;
  t.size_px = fs;
  t.x = x + 0.5f * (len - tw);
  t.y = y - 1.4f * fs;
  t.rgba = white;
  s->texts.push_back(t);
}

/// A screen centred over the view: a large title, then its lines.
void AddPanel(const ScreenPanel& p, const SceneOptions& o, float k, Scene* s) {
  if (p.title.empty()) return;
  const float fs = 19.0f * k, lh = 1.35f * fs, ts = p.title_scale * fs, m = 16.0f * k;
  float w = TextWidth(p.title, ts);
  for (const auto& l : p.lines) w = std::max(w, TextWidth(l, fs));
  w += 2 * m;
  const float h = 1.25f * ts + lh * static_cast<float>(p.lines.size()) + 1.5f * m;
  const float x = std::clamp(p.anchor_x * static_cast<float>(o.width) - 0.5f * w - (p.anchor_x - 0.5f) * (w + 2 * m),
                             m, std::max(m, static_cast<float>(o.width) - w - m));
  const float y = std::max(m, 0.5f * (static_cast<float>(o.height) - h));
  s->rects.push_back(Rect{x, y, w, h, Vector4f(0.05f, 0.06f, 0.08f, 0.78f)});
  Text t;
  t.text = p.title;
  t.size_px = ts;
  t.x = x + 0.5f * (w - TextWidth(p.title, ts));
  t.y = y + 0.5f * m;
  t.rgba = p.title_rgba;
  s->texts.push_back(t);
  for (size_t i = 0; i < p.lines.size(); ++i) {
    const bool mark = p.lines[i].rfind("> ", 0) == 0;
    const float ly = y + 0.5f * m + 1.25f * ts + lh * static_cast<float>(i);
    if (mark) s->rects.push_back(Rect{x + 0.5f * m, ly - 0.1f * fs, w - m, lh, Vector4f(0.25f, 0.45f, 0.85f, 0.55f)});
    Text l;
    l.text = p.lines[i];
    l.size_px = fs;
    l.x = x + m;
    l.y = ly;
    s->texts.push_back(l);
  }
}

/// The C_stop gauge at the bottom left: the bar spans [lo, hi]; a stop is issued when
/// C_stop < beta, marked (and named) on the bar.
void AddGauge(const FrameInput& in, const SceneOptions& o, float k, Scene* s) {
  const float fs = 19.0f * k, lh = 1.35f * fs, m = 12.0f * k;
  const Vector4f white(0.96f, 0.97f, 0.98f, 1);
  char buf[96];
  const float lo = -0.5f, hi = 2.5f;
  const float bw = 300 * k, bh = 16 * k;
  const float bx = m, by = static_cast<float>(o.height) - m - bh;
  Rect bg{bx - 0.5f * m, by - lh - 0.5f * m, bw + m, bh + lh + m, Vector4f(0.05f, 0.06f, 0.08f, 0.55f)};
  s->rects.push_back(bg);
  s->rects.push_back(Rect{bx, by, bw, bh, Vector4f(0.18f, 0.19f, 0.22f, 0.95f)});
  // The monitor's C_stop; during a stop and its hold (when the monitor does not judge) the
  // one that triggered the stop.
  const bool at_stop = !std::isfinite(in.c_stop_min) && std::isfinite(in.c_stop_at_stop);
  const double c = at_stop ? in.c_stop_at_stop : in.c_stop_min;
  if (std::isfinite(c)) {
    const float u = std::clamp((static_cast<float>(c) - lo) / (hi - lo), 0.0f, 1.0f);
    Vector4f col(0.3f, 0.85f, 0.35f, 1);
    if (c < in.beta) col = Vector4f(0.95f, 0.22f, 0.18f, 1);
    else if (c < in.beta + 0.4) col = Vector4f(0.98f, 0.72f, 0.15f, 1);
    s->rects.push_back(Rect{bx, by, u * bw, bh, col});
  }
  const float ub = std::clamp((static_cast<float>(in.beta) - lo) / (hi - lo), 0.0f, 1.0f);
  s->rects.push_back(Rect{bx + ub * bw - 1.5f * k, by - 3 * k, 3 * k, bh + 6 * k, white});
  Text bl;  // the threshold named where it sits on the bar
  bl.text = "beta";
  bl.size_px = 0.8f * fs;
  bl.x = bx + ub * bw + 4 * k;
  bl.y = by + 0.5f * (bh - 1.2f * bl.size_px);
  bl.rgba = white;
  s->texts.push_back(bl);
  if (at_stop) std::snprintf(buf, sizeof buf, "C_stop %6.2f at the stop    stop below beta %.2f", c, in.beta);
  else if (std::isfinite(c)) std::snprintf(buf, sizeof buf, "C_stop min %6.2f    stop below beta %.2f", c, in.beta);
  else std::snprintf(buf, sizeof buf, "C_stop min   --     stop below beta %.2f", in.beta);
  Text t;
  t.text = buf;
  t.x = bx;
  t.y = by - lh;
  t.size_px = fs;
  t.rgba = white;
  s->texts.push_back(t);
}

void AddHud(const FrameInput& in, const SceneOptions& o, Scene* s) {
  const float k = std::max(0.35f, static_cast<float>(o.height) / 720.0f);
  AddPanel(in.panel, o, k, s);
  if (!in.flight_hud) {  // a screen replaces the flight HUD
    if (in.legend) AddLegend(in, o, k, s);
    return;
  }
  const float fs = 19.0f * k, lh = 1.35f * fs, m = 12.0f * k;
  struct Line {
    std::string text;
    Vector4f rgba;
  };
  std::vector<Line> lines;
  char buf[256];
  const Vector4f white(0.96f, 0.97f, 0.98f, 1);
  lines.push_back({in.world && !in.world->name.empty() ? "skystop  |  " + in.world->name : "skystop", white});
  std::snprintf(buf, sizeof buf, "t %7.2f s    speed %5.2f m/s    alt %5.2f m", in.t, in.speed, in.p_W.z());
  lines.push_back({buf, white});
  if (in.has_safety) {
    Vector4f c(0.45f, 0.95f, 0.45f, 1);
    if (in.state == safety::SupervisorState::kStopping) c = Vector4f(1.0f, 0.35f, 0.3f, 1);
    if (in.state == safety::SupervisorState::kHolding) c = Vector4f(1.0f, 0.78f, 0.25f, 1);
    std::snprintf(buf, sizeof buf, "safety %s  |  %s    stops %d",
                  in.safety_mode.empty() ? "?" : in.safety_mode.c_str(), safety::ToString(in.state),
                  in.stops_issued);
    lines.push_back({buf, c});
  }
  for (const auto& h : in.hud_lines) lines.push_back({h, white});
  const GuidanceText guide = DescribeGuidance(in);
  if (!in.has_safety && !guide.headline.empty()) {
    // Safety off stays in sight: a red tag at the top centre, every frame.
    const float ts = 24.0f * k, tw = TextWidth(guide.headline, ts) + 2 * m;
    const float tx = 0.5f * (static_cast<float>(o.width) - tw);
    s->rects.push_back(Rect{tx, m, tw, 1.45f * ts, Vector4f(0.55f, 0.05f, 0.05f, 0.8f)});
    Text tag;
    tag.text = guide.headline;
    tag.size_px = ts;
    tag.x = tx + m;
    tag.y = m + 0.15f * ts;
    tag.rgba = white;
    s->texts.push_back(tag);
  } else {
    AddGuidanceBanner(guide, o, k, s);
  }
  AddStickPicture(in, o, k, s);

  size_t widest = 0;
  for (const auto& l : lines) widest = std::max(widest, l.text.size());
  Rect panel;
  panel.x = m;
  panel.y = m;
  panel.w = 0.5f * fs * static_cast<float>(widest) + 2 * m;
  panel.h = lh * static_cast<float>(lines.size()) + m;
  panel.rgba = Vector4f(0.05f, 0.06f, 0.08f, 0.55f);
  s->rects.push_back(panel);
  for (size_t i = 0; i < lines.size(); ++i) {
    Text t;
    t.text = lines[i].text;
    t.x = 2 * m;
    t.y = m + 0.5f * m + lh * static_cast<float>(i);
    t.size_px = fs;
    t.rgba = lines[i].rgba;
    s->texts.push_back(t);
  }

  if (in.has_safety) AddGauge(in, o, k, s);
  if (in.legend) AddLegend(in, o, k, s);  // last: it keeps clear of every text laid out before it
}

/// The collision: a red ring and cross at the contact point (over everything) and its
/// object's name beside it on screen (at the top when the point is out of view).
void AddCollision(const FrameInput& in, const Camera& cam, Scene* s) {
  const Vector3f c = in.collision_W.cast<float>();
  const Vector4f red(1.0f, 0.12f, 0.1f, 1);
  Point ring;
  ring.p_W = c;
  ring.rgba = red;
  ring.size_m = 0.45f;
  ring.shape = PointShape::kRing;
  ring.layers = kLayerAll;
  s->points.push_back(ring);
  Point cross = ring;
  cross.size_m = 0.25f;
  cross.shape = PointShape::kCross;
  s->points.push_back(cross);
  const float k = std::max(0.35f, static_cast<float>(s->height) / 720.0f);
  Text t;
  t.text = "HIT: " + (in.collision_object.empty() ? std::string("an obstacle") : in.collision_object);
  t.size_px = 22.0f * k;
  t.rgba = red;
  Eigen::Vector2f px;
  if (ProjectToPixel(cam, s->width, s->height, c, &px) && px.x() >= 0 && px.y() >= 0 &&
      px.x() < static_cast<float>(s->width) && px.y() < static_cast<float>(s->height)) {
    t.x = std::min(px.x() + 14.0f * k, static_cast<float>(s->width) - TextWidth(t.text, t.size_px) - 4.0f);
    t.y = std::max(0.0f, px.y() - 30.0f * k);
  } else {
    t.text += " (out of view)";
    t.x = 0.5f * (static_cast<float>(s->width) - TextWidth(t.text, t.size_px));
    t.y = 60.0f * k;
  }
  s->rects.push_back(Rect{t.x - 4 * k, t.y, TextWidth(t.text, t.size_px) + 8 * k, 1.3f * t.size_px,
                          Vector4f(0.05f, 0.06f, 0.08f, 0.7f)});
  s->texts.push_back(t);
}

}  // namespace

const char* ToString(CameraMode mode) {
  switch (mode) {
    case CameraMode::kFollow: return "follow";
    case CameraMode::kFpv: return "fpv";
    case CameraMode::kTop: return "top";
    case CameraMode::kClose: return "close";
    case CameraMode::kFpvLevel: return "fpv-level";
  }
  return "?";
}

CameraMode ParseCameraMode(const std::string& s, const std::string& field) {
  if (s == "follow") return CameraMode::kFollow;
  if (s == "fpv") return CameraMode::kFpv;
  if (s == "top") return CameraMode::kTop;
  if (s == "close") return CameraMode::kClose;
  if (s == "fpv-level") return CameraMode::kFpvLevel;
  throw InputError(field + ": expected follow, close, fpv, fpv-level or top, got '" + s + "'");
}

FrameInput StartPose(const World& world) {
  FrameInput in;
  in.world = &world;
  in.p_W = world.start_W;
  in.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(world.start_yaw, Eigen::Vector3d::UnitZ()));
  return in;
}

Camera MakeCamera(CameraMode mode, const FrameInput& in, float aspect, float top_window) {
  switch (mode) {
    case CameraMode::kFollow:
    case CameraMode::kClose:
      return FollowCamera(in.p_W, Heading(in.q_WB), mode == CameraMode::kClose);
    case CameraMode::kFpv:
    case CameraMode::kFpvLevel: {
      // Level: the body's heading alone, so the horizon stays put while a stop pitches it.
      const Eigen::Matrix3f R = mode == CameraMode::kFpv
                                    ? Eigen::Matrix3f(in.q_WB.toRotationMatrix().cast<float>())
                                    : Eigen::Matrix3f(Eigen::AngleAxisf(static_cast<float>(Heading(in.q_WB)),
                                                                        Vector3f::UnitZ()));
      const Vector3f p = in.p_W.cast<float>();
      Camera c;
      // Just ahead of the front rotor tips, so that no part of the vehicle is in view.
      const float ahead = static_cast<float>(in.arm_length * std::sqrt(0.5) + in.rotor_radius + 0.01);
      c.eye = p + R * Vector3f(ahead, 0, 0.0f);
      c.target = c.eye + R * Vector3f::UnitX();
      c.up = R * Vector3f::UnitZ();
      c.fovy = static_cast<float>(75.0 * kPi / 180.0);
      c.znear = 0.02f;
      return c;
    }
    case CameraMode::kTop: {
      Vector3f lo = Vector3f::Zero(), hi = Vector3f::Zero();
      if (in.world) {
        lo = in.world->bounds_min.cast<float>();
        hi = in.world->bounds_max.cast<float>();
      }
      if ((hi - lo).head<2>().minCoeff() <= 0) {
        lo = in.p_W.cast<float>() - Vector3f(10, 10, 0);
        hi = in.p_W.cast<float>() + Vector3f(10, 10, 5);
      }
      Vector3f mid = 0.5f * (lo + hi);
      float half = 1.04f * std::max(0.5f * (hi.y() - lo.y()), 0.5f * (hi.x() - lo.x()) / aspect);
      if (top_window > 0) {  // centred on the vehicle, top_window metres across the shorter side
        mid = in.p_W.cast<float>();
        half = 0.5f * top_window / std::min(1.0f, aspect);
      }
      Camera c;
      c.ortho = true;
      c.eye = Vector3f(mid.x(), mid.y(), hi.z() + 60.0f);
      c.target = Vector3f(mid.x(), mid.y(), 0);
      c.up = Vector3f::UnitY();
      c.ortho_half_height = half;
      c.znear = 1.0f;
      c.zfar = hi.z() + 80.0f;
      return c;
    }
  }
  return Camera{};
}

Camera CollisionCamera(const World& world, const Eigen::Vector3d& contact_W, const Eigen::Vector3d& from_W,
                       float aspect, float screen_x) {
  Eigen::Vector3d back = from_W - contact_W;
  back.z() = 0;
  const double base = back.norm() > 1e-6 ? std::atan2(back.y(), back.x()) : 0.0;
  const double dist = 3.5, fovy = 60.0 * kPi / 180.0;
  auto sees = [&](const Eigen::Vector3d& eye) {
    const Eigen::Vector3d d = eye - contact_W;
    const double len = d.norm();
    const Eigen::Vector3d u = d / len;
    for (const Obstacle& o : world.obstacles) {
      double t;
      if (o.Raycast(contact_W + 0.2 * u, u, len - 0.2, &t)) return false;
    }
    return true;
  };
  Eigen::Vector3d eye = contact_W + Eigen::Vector3d(dist * std::cos(base), dist * std::sin(base), 1.5);
  // Behind the approach first, then alternately to either side, round to the front; a
  // little higher each lap (over a wall seen from the wrong side).
  bool found = false;
  for (int lap = 0; lap < 3 && !found; ++lap)
    for (int k = 0; k <= 16 && !found; ++k) {
      const double a = base + (k % 2 ? 1.0 : -1.0) * static_cast<double>((k + 1) / 2) * (kPi / 8);
      const double r = dist * (1.0 - 0.25 * lap);
      const Eigen::Vector3d e = contact_W + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 1.5 + 1.5 * lap);
      if (e.z() > 0.3 && sees(e)) {
        eye = e;
        found = true;
      }
    }
  Camera c;
  c.eye = eye.cast<float>();
  c.fovy = static_cast<float>(fovy);
  c.up = Vector3f::UnitZ();
  // Aim so that the contact lands at screen_x: turn the view by the angle that offsets it.
  const Vector3f to = contact_W.cast<float>() - c.eye;
  const Vector3f f = to.normalized();
  Vector3f right = f.cross(Vector3f::UnitZ());
  if (right.norm() < 1e-4f) right = Vector3f::UnitX();
  right.normalize();
  const float half_w = std::tan(0.5f * c.fovy) * aspect;
  const float x_ndc = 2.0f * screen_x - 1.0f;
  c.target = contact_W.cast<float>() - right * (x_ndc * half_w * to.norm());
  c.znear = 0.05f;
  c.zfar = 300.0f;
  return c;
}

Camera MinimapCamera(const FrameInput& in, float half_height_m) {
  Camera c;
  c.ortho = true;
  const Vector3f p = in.p_W.cast<float>();
  const float top = in.world ? static_cast<float>(std::max(in.world->bounds_max.z(), 5.0)) : 10.0f;
  c.eye = Vector3f(p.x(), p.y(), top + 40.0f);
  c.target = Vector3f(p.x(), p.y(), 0);
  c.up = Vector3f::UnitY();
  c.ortho_half_height = half_height_m;
  c.znear = 1.0f;
  c.zfar = top + 60.0f;
  return c;
}

CameraRig::CameraRig(CameraMode mode, double tau) : mode_(mode), tau_(tau) {}

void CameraRig::set_mode(CameraMode mode) {
  mode_ = mode;
  has_state_ = false;
}

void CameraRig::Reset() { has_state_ = false; }

Camera CameraRig::Update(const FrameInput& in, float aspect) {
  if (mode_ != CameraMode::kFollow && mode_ != CameraMode::kClose) return MakeCamera(mode_, in, aspect, top_window_);
  const double yaw = Heading(in.q_WB);
  const double dt = in.t - t_;
  if (!has_state_ || !(dt >= 0) || dt > 2.0) {
    focus_W_ = in.p_W;
    yaw_ = yaw;
  } else {
    // First-order lag on sim time; position follows faster than heading.
    const double ap = 1.0 - std::exp(-dt / (0.4 * tau_));
    const double ay = 1.0 - std::exp(-dt / tau_);
    focus_W_ += ap * (in.p_W - focus_W_);
    yaw_ = WrapAngle(yaw_ + ay * WrapAngle(yaw - yaw_));
  }
  const bool snap = !has_state_;
  has_state_ = true;
  t_ = in.t;
  Camera cam = FollowCamera(focus_W_, yaw_, mode_ == CameraMode::kClose);
  if (in.world) KeepInSight(*in.world, in.p_W, snap ? -1.0 : dt, &cam);
  return cam;
}

namespace {
// The first obstacle the segment from o along unit d meets within len (len if none).
double FirstHit(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double len) {
  double best = len;
  for (const Obstacle& ob : w.obstacles) {
    double t;
    if (ob.Raycast(o, d, best, &t) && t < best) best = t;
  }
  return best;
}
}  // namespace

void CameraRig::KeepInSight(const World& w, const Eigen::Vector3d& vehicle_W, double dt, Camera* cam) {
  // Sight lines are cast from the vehicle, not from the look-at point (which may lie inside
  // a trunk the vehicle is held in front of). The look-at point comes back towards the
  // vehicle until the line to it is free; the eye sits on a spring arm from the vehicle: it
  // jumps in at once to stay in front of anything on the line, and eases back out.
  constexpr double kClear = 0.25, kArmMin = 0.3, kEaseOut = 0.6;  // m, m, s
  const Eigen::Vector3d target = cam->target.cast<double>();
  const Eigen::Vector3d to_target = target - vehicle_W;
  const double lt = to_target.norm();
  if (lt > 1e-6) {
    const double free = FirstHit(w, vehicle_W, to_target / lt, lt + kClear);
    if (free < lt + kClear) cam->target = (vehicle_W + to_target * std::max(0.0, (free - kClear) / lt)).cast<float>();
  }
  const Eigen::Vector3d arm = cam->eye.cast<double>() - vehicle_W;
  const double len = arm.norm();
  if (len < 1e-6) return;
  const Eigen::Vector3d dir = arm / len;
  const double hit = FirstHit(w, vehicle_W, dir, len + kClear);
  double want = hit < len + kClear ? hit - kClear : len;
  want = std::clamp(want, std::min({kArmMin, 0.5 * hit, len}), len);
  if (dt < 0 || want < arm_ || !(arm_ > 0)) {
    arm_ = want;
  } else {
    arm_ += (want - arm_) * (1.0 - std::exp(-dt / kEaseOut));
  }
  cam->eye = (vehicle_W + dir * arm_).cast<float>();
}

void BuildScene(const FrameInput& in, const Camera& camera, const SceneOptions& opts, Scene* s) {
  // Long (157 lines) because: the frame's layers in drawing order (world, map, track, safety overlay,
  // vehicle, minimap), each a few lines over the same camera, options and scratch lists.
  SKYSTOP_CHECK(in.world != nullptr);
  const World& w = *in.world;
  s->Clear();
  s->width = opts.width;
  s->height = opts.height;
  s->camera = camera;

  // Lighting: the shadow map covers the region the camera looks at.
  Lighting& L = s->lighting;
  if (camera.ortho) {
    const Vector3f lo = w.bounds_min.cast<float>(), hi = w.bounds_max.cast<float>();
    L.shadow_center_W = Vector3f(camera.target.x(), camera.target.y(), 0.5f * (lo.z() + hi.z()));
    L.shadow_radius = std::clamp(camera.ortho_half_height * 1.6f, 5.0f, 80.0f);
    L.fog_density = 0.0f;
    L.shadows = false;  // a map reads better without long shadows
  } else {
    const Vector3f lo = w.bounds_min.cast<float>(), hi = w.bounds_max.cast<float>();
    const float half_diag = 0.5f * (hi - lo).head<2>().norm();
    if (half_diag <= 45.0f) {
      // The whole arena in one shadow map that never moves: the casters are static, so the
      // renderer draws it once (a map that follows the camera is redrawn whenever it moves,
      // a 10 ms hitch on llvmpipe every few seconds of flight).
      L.shadow_center_W = Vector3f(0.5f * (lo.x() + hi.x()), 0.5f * (lo.y() + hi.y()), 2.0f);
      L.shadow_radius = half_diag;
    } else {
      // A large arena: centred ahead of the camera, snapped to a 4 m grid so that the renderer
      // can keep its shadow map for many frames while the camera moves.
      const Vector3f f = (camera.target - camera.eye).normalized();
      const Vector3f c = camera.eye + 12.0f * Vector3f(f.x(), f.y(), 0);
      L.shadow_center_W = Vector3f(4.0f * std::round(c.x() / 4.0f), 4.0f * std::round(c.y() / 4.0f), 2.0f);
      L.shadow_radius = 26.0f;
    }
  }

  // Ground, bounds, start and goal.
  Vector3f lo = w.bounds_min.cast<float>(), hi = w.bounds_max.cast<float>();
  const Vector3f mid = 0.5f * (lo + hi);
  Instance g;
  g.mesh = kMeshGround;
  const float gs = std::max((hi - lo).head<2>().maxCoeff(), 20.0f) + 600.0f;
  g.model_W = Translate(Vector3f(mid.x(), mid.y(), 0)) * Scale(Vector3f(gs, gs, 1));
  bool indoor = false;  // a ceiling makes it a hall: concrete floor instead of grass
  for (const Obstacle& o : w.obstacles) indoor = indoor || o.tag == "ceiling" || o.tag == "roof";
  g.rgba = indoor ? Vector4f(0.52f, 0.52f, 0.50f, 1) : Vector4f(0.43f, 0.47f, 0.36f, 1);
  g.material = Material::kGround;
  g.cast_shadow = false;
  s->instances.push_back(g);
  if ((hi - lo).head<2>().minCoeff() > 0) {
    Polyline b;
    const float z = 0.02f;
    b.points_W = {{lo.x(), lo.y(), z}, {hi.x(), lo.y(), z}, {hi.x(), hi.y(), z}, {lo.x(), hi.y(), z}, {lo.x(), lo.y(), z}};
    b.rgba = palette::kBounds;
    b.width_px = 2;
    s->lines.push_back(b);
  }
  AddObstacles(w, camera.ortho, s);
  Circle(Vector3f(static_cast<float>(w.start_W.x()), static_cast<float>(w.start_W.y()), 0.02f), 0.5f,
         palette::kStart, 2, kLayerAll, &s->lines);
  const Vector3f goal = w.goal_W.cast<float>();
  const float gr = static_cast<float>(w.goal_radius);
  Instance gi;
  gi.mesh = kMeshSphere;
  gi.model_W = Translate(goal) * Scale(Vector3f::Constant(gr));
  gi.rgba = Vector4f(0.2f, 0.95f, 0.4f, 0.28f);
  gi.material = Material::kGoal;
  gi.cast_shadow = false;
  s->instances.push_back(gi);
  Circle(goal, gr, palette::kGoal, 2, kLayerAll, &s->lines);
  Circle(Vector3f(goal.x(), goal.y(), 0.02f), gr, Vector4f(0.3f, 1.0f, 0.5f, 0.7f), 2, kLayerAll, &s->lines);
  Polyline pole;
  pole.points_W = {Vector3f(goal.x(), goal.y(), 0.0f), Vector3f(goal.x(), goal.y(), goal.z() + 2 * gr)};
  pole.rgba = Vector4f(0.3f, 1.0f, 0.5f, 0.6f);
  pole.width_px = 2;
  s->lines.push_back(pole);

  // Observed map and track.
  if (in.voxels_W) {
    // Voxels as one square sprite each (a wall seen from an aisle is ~10k of them: as cubes they
    // were 24 vertices each, most of a software renderer's frame).
    // Slightly smaller than a cell, so that neighbours stay apart and overlap less.
    const float vs = 0.9f * static_cast<float>(in.voxel_size);
    const Vector3f near_W = in.p_W.cast<float>();
    const Vector3f eye = camera.eye;
    std::vector<std::pair<float, const Eigen::Vector3f*>> near;
    for (const auto& v : *in.voxels_W) {
      // Only the map around the vehicle, where the safety module reasons (its trigger bound is
      // under 2 m, escape points within 4 m); the rest clutters.
      if ((v - near_W).squaredNorm() > 16.0f) continue;
      // Nor the ones at the camera: they would fill the picture.
      const float d2 = camera.ortho ? 0.0f : (v - eye).squaredNorm();
      if (!camera.ortho && d2 < 0.36f) continue;
      near.emplace_back(d2, &v);
    }
    // Near to far, so that the depth test rejects the hidden ones before they are shaded.
    std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    // Seen from above (the minimap, the top camera) only the highest voxel of each column
    // shows: a 3 m wall is 30 voxels deep there, drawn 30 times over for one.
    std::unordered_map<uint64_t, const Eigen::Vector3f*> top;
    const float inv = 1.0f / static_cast<float>(in.voxel_size);
    for (const auto& e : near) {
      // Shift the column's x as unsigned: a negative x shifted as signed is undefined.
      const uint64_t key = (static_cast<uint64_t>(static_cast<uint32_t>(std::lround(e.second->x() * inv))) << 32) |
                           static_cast<uint64_t>(static_cast<uint32_t>(std::lround(e.second->y() * inv)));
      auto [it, fresh] = top.emplace(key, e.second);
      if (!fresh && e.second->z() > it->second->z()) it->second = e.second;
    }
    const bool held = in.state == safety::SupervisorState::kHolding;
    auto add = [&](const Eigen::Vector3f& v, uint8_t layers) {
      Point p;
      p.p_W = v;
      p.rgba = HeightColour(v.z());
      if (held && (v - near_W).squaredNorm() < kHoldClear * kHoldClear) return;  // clear the vehicle and its arrows
      p.size_m = vs;
      p.shape = PointShape::kSquare;
      p.layers = layers;
      s->points.push_back(p);
    };
    if (!camera.ortho)
      for (const auto& e : near) add(*e.second, kLayerMain);
    for (const auto& kv : top) add(*kv.second, camera.ortho ? kLayerAll : kLayerMinimap);
  }
  if (in.track_W && in.track_W->size() >= 2) {
    Polyline t;
    for (const auto& p : *in.track_W) t.points_W.push_back(p.cast<float>());
    t.rgba = palette::kTrack;
    t.width_px = 2;
    s->lines.push_back(std::move(t));
  }

  if (opts.vehicle) {
    const size_t first_point = s->points.size(), first_line = s->lines.size();
    AddVehicle(in, s);
    if (camera.ortho) {  // the map view shows the minimap's vehicle marker
      for (size_t i = first_point; i < s->points.size(); ++i) s->points[i].layers |= kLayerMain;
      for (size_t i = first_line; i < s->lines.size(); ++i) s->lines[i].layers |= kLayerMain;
    }
  }
  if (opts.safety_overlay && in.diag) AddSafety(in, camera, s);
  if (in.collided) AddCollision(in, camera, s);
  // Minimap in the top-right corner (not when the main view is already the map).
  if (opts.minimap && !camera.ortho) {
    const float k = std::max(0.5f, static_cast<float>(opts.height) / 720.0f);
    const float side = std::round(0.30f * static_cast<float>(std::min(opts.width, opts.height)));
    const float m = std::round(12.0f * k);
    s->minimap.enabled = true;
    s->minimap.camera = MinimapCamera(in);
    s->minimap.rect = Rect{static_cast<float>(opts.width) - side - m, m, side, side,
                           Vector4f(0.10f, 0.11f, 0.13f, 1)};
    const Rect& r = s->minimap.rect;
    const float e = std::max(1.0f, 2.0f * k);
    const Vector4f edge(0.95f, 0.95f, 0.95f, 0.9f);
    s->rects.push_back(Rect{r.x - e, r.y - e, r.w + 2 * e, e, edge});
    s->rects.push_back(Rect{r.x - e, r.y + r.h, r.w + 2 * e, e, edge});
    s->rects.push_back(Rect{r.x - e, r.y, e, r.h, edge});
    s->rects.push_back(Rect{r.x + r.w, r.y, e, r.h, edge});
  }
  if (opts.hud && camera.ortho) AddScaleBar(camera, opts, std::max(0.35f, static_cast<float>(opts.height) / 720.0f), s);
  if (opts.hud) AddHud(in, opts, s);  // last: the legend keeps clear of what is laid out
}

}  // namespace skystop::render
