#include "app/falsify/families.h"

#include "engine/errors.h"
#include "engine/world.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace skystop::app::falsify {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Every generated world (but the arenas) lives in this box; flights go along +x from the start.
const Eigen::Vector3d kBoundsMin(-4, -7, 0), kBoundsMax(18, 7, 6);
constexpr double kWallHeight = 5.0;  // walls stand on the ground, 5 m tall
constexpr double kMinStartDistance = 0.2;  // an obstacle closer to the start is dropped (LoadWorld needs 0.17)
// Time limits. A flight is aimed at most 17 s out; a slow one (down to kMinSpeed) as long as
// it takes to cover kSlowReach, at most kMaxAimTime, and it flies on kSlowTail past its aim
// (3 s for a fast one), so that a 5 mm/s creep reaches what it is aimed at.
constexpr double kMinSpeed = 0.005;    // m/s: the slowest stick the pilots push
constexpr double kSlowReach = 0.6;     // m
constexpr double kSlowTail = 0.05;     // m
constexpr double kMaxAimTime = 100.0;  // s
constexpr double kHorizon = kMaxAimTime + 2.0;  // s of nominal flight simulated

double Clamp01(double u) { return std::clamp(u, 0.0, 1.0); }
double Lerp(double u, double lo, double hi) { return lo + (hi - lo) * Clamp01(u); }
double LogLerp(double u, double lo, double hi) { return lo * std::pow(hi / lo, Clamp01(u)); }
/// Index of the first cumulative bound above u.
int Pick(double u, std::initializer_list<double> cumulative) {
  int i = 0;
  for (double c : cumulative) {
    if (u < c) return i;
    ++i;
  }
  return i - 1;
}
double RoundUpHalf(double t) { return std::ceil(t * 2.0 - 1e-9) / 2.0; }

/// Short decimal text: at most 4 decimals, no trailing zeros, no "-0".
std::string Num(double x, int prec = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  std::string s = b;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

Eigen::Vector3d Left(const Eigen::Vector3d& t) { return Eigen::Vector3d(-t.y(), t.x(), 0.0); }
Eigen::Vector3d RotZ(const Eigen::Vector3d& v, double a) {
  return Eigen::Vector3d(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y(), v.z());
}
double Heading(const Eigen::Vector3d& t) { return std::atan2(t.y(), t.x()); }

/// The decoded parameters, in order, as "key=value" words.
class Params {
 public:
  void Add(const std::string& k, const std::string& v) { words_.push_back(k + "=" + v); }
  void Add(const std::string& k, double v, int prec = 3) { Add(k, Num(v, prec)); }
  std::string Text() const {
    std::string s;
    for (const auto& w : words_) s += (s.empty() ? "" : " ") + w;
    return s;
  }

 private:
  std::vector<std::string> words_;
};

// ---------------------------------------------------------------- pilots

/// One timeline entry: a heading-frame stick command from t on (m/s, rad/s).
struct Stick {
  double t = 0, forward = 0, left = 0, up = 0, yaw_rate = 0;
};

Stick MakeStick(double t, const Eigen::Vector3d& body_v, double yaw_rate = 0) {
  return {t, body_v.x(), body_v.y(), body_v.z(), yaw_rate};
}

/// Where the sticks would take the vehicle with nothing in the way: a kinematic model of the
/// velocity controller (first-order lag towards the command, acceleration-limited), used only
/// to aim the obstacles at the flight. Positions are relative to the start.
struct Nominal {
  static constexpr double kDt = 0.02;
  std::vector<Eigen::Vector3d> p;
  std::vector<double> yaw;

  size_t Index(double t) const {
    return std::min(p.size() - 1, static_cast<size_t>(std::max(0.0, std::round(t / kDt))));
  }
  Eigen::Vector3d At(double t) const { return p[Index(t)]; }
  double Yaw(double t) const { return yaw[Index(t)]; }
  /// The horizontal direction of motion at t (the heading when hovering or flying vertically).
  Eigen::Vector3d Tangent(double t) const {
    Eigen::Vector3d d = At(t + 0.1) - At(t - 0.1);
    d.z() = 0;
    if (d.norm() > 1e-4) return d.normalized();
    return Eigen::Vector3d(std::cos(Yaw(t)), std::sin(Yaw(t)), 0.0);
  }
  /// First time the vehicle is `d` from the start; +inf if never.
  double TimeAtDistance(double d) const {
    for (size_t i = 0; i < p.size(); ++i)
      if (p[i].norm() >= d) return i * kDt;
    return kInf;
  }
  /// First time start + p leaves [lo, hi]; +inf if never.
  double TimeLeaving(const Eigen::Vector3d& start, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    for (size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d q = start + p[i];
      if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) return i * kDt;
    }
    return kInf;
  }
};

Nominal Simulate(const std::vector<Stick>& sticks, double yaw0, double horizon) {
  constexpr double kTau = 0.25, kAccelXy = 4.0, kAccelZ = 3.0;
  Nominal n;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  double yaw = yaw0;
  size_t k = 0;
  Stick cur;
  for (double t = 0; t <= horizon + 1e-9; t += Nominal::kDt) {
    n.p.push_back(p);
    n.yaw.push_back(yaw);
    while (k < sticks.size() && sticks[k].t <= t + 1e-9) cur = sticks[k++];
    const Eigen::Vector3d cmd = RotZ(Eigen::Vector3d(cur.forward, cur.left, cur.up), yaw);
    Eigen::Vector3d a = (cmd - v) / kTau;
    const double axy = a.head<2>().norm();
    if (axy > kAccelXy) a.head<2>() *= kAccelXy / axy;
    a.z() = std::clamp(a.z(), -kAccelZ, kAccelZ);
    v += a * Nominal::kDt;
    p += v * Nominal::kDt;
    yaw += cur.yaw_rate * Nominal::kDt;
  }
  return n;
}

constexpr int kPilotDims = 10;

/// How long the nominal flight is simulated (s): 20 s, or for a slow last leg from t_move at
/// v_end what it needs to cover kSlowReach (at most kHorizon).
double NominalHorizon(double t_move, double v_end) {
  return std::min(kHorizon, std::max(20.0, t_move + kSlowReach / v_end + 2.0));
}

/// How a family wants its pilot: the direction of flight (zero: the pilot's slot picks
/// forward / left / right / back), the speed range, and the box the aim must stay in.
struct PilotOptions {
  Eigen::Vector3d body_dir = Eigen::Vector3d::Zero();
  std::string dir_label;
  double v_lo = kMinSpeed, v_hi = 8.0;
  bool allow_operator = true;
  Eigen::Vector3d start = Eigen::Vector3d(0, 0, 1.5);
  Eigen::Vector3d lo = kBoundsMin + Eigen::Vector3d(0.5, 0.5, 0.3);
  Eigen::Vector3d hi = kBoundsMax - Eigen::Vector3d(0.5, 0.5, 0.5);
};

/// A decoded pilot and where it aims: the obstacle goes where the nominal flight is at t_aim.
struct PilotPlan {
  std::string kind;  ///< constant | piecewise | creep | hover_go | operator
  std::vector<Stick> sticks;
  double yaw0 = 0;   ///< start heading (rad): the commanded body direction flies along +x
  Nominal path;
  double t_move = 0;            ///< when the approach starts (s)
  double t_lo = 0, t_hi = 0;    ///< the range of aim times
  double t_aim = 0;             ///< when the nominal flight meets the obstacle (s)
  double v_end = 0;             ///< speed of the approach's last leg (m/s; timelines)
  double max_time = 10;         ///< s
  // The operator model (kind == operator): flies from the start to a goal `goal_distance`
  // ahead along +x.
  double speed = 0, lookahead = 0, margin = 0, stick_noise = 0, reaction_time = 0, goal_distance = 0;
  Params params;
  bool IsOperator() const { return kind == "operator"; }
};

/// The operator model's parameters (u[1], u[4]..u[9]) and where it aims: straight at its goal.
void DecodeOperator(const double* u, PilotPlan* p) {
  PilotPlan& pl = *p;
  pl.speed = Lerp(u[1], 0.8, 4.0);
  pl.lookahead = Lerp(u[5], 0.8, 4.0);
  pl.margin = Lerp(u[6], -0.05, 0.35);
  pl.stick_noise = Lerp(u[7], 0.0, 1.2);
  pl.reaction_time = Lerp(u[8], 0.1, 0.5);
  pl.goal_distance = Lerp(u[9], 6.0, 14.0);
  pl.params.Add("speed", pl.speed, 2);
  pl.params.Add("lookahead", pl.lookahead, 2);
  pl.params.Add("margin", pl.margin, 3);
  pl.params.Add("stick_noise", pl.stick_noise, 2);
  pl.params.Add("reaction", pl.reaction_time, 2);
  pl.params.Add("goal_dist", pl.goal_distance, 1);
  // Straight at the goal, at speed: what the obstacles are aimed at.
  pl.sticks = {MakeStick(0, Eigen::Vector3d(pl.speed, 0, 0))};
  pl.path = Simulate(pl.sticks, 0.0, 20.0);
  const double s_aim = Lerp(u[4], 1.0, pl.goal_distance - 1.5);
  pl.t_lo = 1.0 / pl.speed;
  pl.t_hi = (pl.goal_distance - 1.5) / pl.speed;
  pl.t_aim = s_aim / pl.speed + 0.3;
  pl.max_time = std::clamp(RoundUpHalf(pl.goal_distance / pl.speed * 1.4 + 3.0), 6.0, 20.0);
  pl.params.Add("aim_dist", s_aim, 2);
}

/// The direction of flight in the heading frame (the family's, else forward / left / right /
/// back from u_dir), and the start heading that points it at +x.
Eigen::Vector3d DecodeDirection(double u_dir, const PilotOptions& opt, PilotPlan* pl) {
  Eigen::Vector3d dir = opt.body_dir;
  std::string dir_label = opt.dir_label;
  if (dir.norm() < 1e-9) {
    static const char* kDirs[] = {"forward", "left", "right", "back"};
    const int d = Pick(u_dir, {0.5, 0.67, 0.84, 1.0});
    const Eigen::Vector3d dirs[] = {{1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {-1, 0, 0}};
    const double yaws[] = {0.0, -90.0, 90.0, 180.0};
    dir = dirs[d];
    dir_label = kDirs[d];
    pl->yaw0 = yaws[d] * kDeg;
  }
  pl->params.Add("dir", dir_label);
  return dir.normalized();
}

/// The nominal flight of a timeline, its aim time (from u_aim, over the times the flight
/// can meet an obstacle within `span` s of t_move) and its time limit.
void AimAndLimitTime(double u_aim, double span, const PilotOptions& opt, PilotPlan* p) {
  PilotPlan& pl = *p;
  pl.path = Simulate(pl.sticks, pl.yaw0, NominalHorizon(pl.t_move, pl.v_end));
  // Aim somewhere the flight gets to: at least 0.5 m out, at most 11 m, inside the arena, and
  // in time (a slow approach gets the time it needs to cover kSlowReach).
  const double slow = kSlowReach / pl.v_end;
  const double t_cap = std::clamp(pl.t_move + slow, 17.0, kMaxAimTime);
  pl.t_lo = std::max(pl.t_move + 0.3, pl.path.TimeAtDistance(0.5));
  pl.t_hi = std::min({pl.t_move + std::max(span, slow), t_cap, pl.path.TimeAtDistance(11.0),
                      pl.path.TimeLeaving(opt.start, opt.lo, opt.hi)});
  if (!std::isfinite(pl.t_lo)) pl.t_lo = t_cap;
  if (!(pl.t_hi >= pl.t_lo)) pl.t_hi = pl.t_lo;
  pl.t_aim = Lerp(u_aim, pl.t_lo, pl.t_hi);
  pl.max_time = std::clamp(RoundUpHalf(pl.t_aim + std::max(3.0, kSlowTail / pl.v_end)), 4.0, kMaxCaseTime);
}

/// Decodes kPilotDims unit values starting at u[0].
PilotPlan DecodePilot(const double* u, const PilotOptions& opt) {
  PilotPlan pl;
  static const char* kKinds[] = {"constant", "piecewise", "creep", "hover_go", "operator"};
  int kind = Pick(u[0], {0.3, 0.5, 0.7, 0.85, 1.0});
  if (kind == 4 && !opt.allow_operator) kind = 0;
  pl.kind = kKinds[kind];
  pl.params.Add("pilot", pl.kind);
  if (pl.IsOperator()) {
    DecodeOperator(u, &pl);
    return pl;
  }
  const Eigen::Vector3d dir = DecodeDirection(u[2], opt, &pl);
  Eigen::Vector3d side = Left(dir);  // a sideways stick for piecewise commands
  side = side.norm() > 1e-9 ? Eigen::Vector3d(side.normalized()) : Eigen::Vector3d(1, 0, 0);
  double yaw_rate = 0;
  if (u[3] >= 0.6) yaw_rate = (u[3] < 0.8 ? 1.0 : -1.0) * Lerp(std::fmod((u[3] - 0.6) * 5.0, 1.0), 2.0, 20.0) * kDeg;
  const double v = LogLerp(u[1], opt.v_lo, opt.v_hi);
  // Turning, the flight curves with radius v / yaw_rate: keep it at 1 m or more, so that a
  // slow flight still goes somewhere rather than circling the start.
  const auto limit_turn = [](double rate, double speed) { return std::clamp(rate, -speed / 1.0, speed / 1.0); };
  yaw_rate = limit_turn(yaw_rate, v);
  switch (kind) {
    case 0:
      pl.sticks = {MakeStick(0, v * dir, yaw_rate)};
      pl.v_end = v;
      pl.params.Add("v", v, 4);
      pl.params.Add("yaw_rate_deg", yaw_rate / kDeg, 1);
      break;
    case 1: {
      const double t1 = Lerp(u[7], 0.5, 4.0);
      const double v2 = std::clamp(v * LogLerp(u[5], 0.2, 3.0), opt.v_lo, opt.v_hi);
      const double lat = Lerp(u[6], -1.0, 1.0) * std::min(v2, 2.0);
      const double yaw2 = limit_turn(u[8] < 0.5 ? 0.0 : Lerp(u[8] * 2 - 1, -20.0, 20.0) * kDeg, std::hypot(v2, lat));
      pl.sticks = {MakeStick(0, v * dir, yaw_rate), MakeStick(t1, v2 * dir + lat * side, yaw2)};
      pl.v_end = std::hypot(v2, lat);
      pl.params.Add("v", v, 4);
      pl.params.Add("yaw_rate_deg", yaw_rate / kDeg, 1);
      pl.params.Add("t_switch", t1, 2);
      pl.params.Add("v2", v2, 4);
      pl.params.Add("lateral2", lat, 4);
      pl.params.Add("yaw_rate2_deg", yaw2 / kDeg, 1);
      break;
    }
    case 2: {
      const double v1 = std::min(Lerp(u[1], 1.0, 4.0), opt.v_hi);
      const double t1 = Lerp(u[7], 1.0, 3.0), rest = Lerp(u[6], 0.5, 2.0);
      const double vc = LogLerp(u[5], kMinSpeed, 0.3);
      pl.sticks = {MakeStick(0, v1 * dir), MakeStick(t1, Eigen::Vector3d::Zero()),
                   MakeStick(t1 + rest, vc * dir)};
      pl.t_move = t1 + rest;
      pl.v_end = vc;
      pl.params.Add("v1", v1, 2);
      pl.params.Add("t1", t1, 2);
      pl.params.Add("rest", rest, 2);
      pl.params.Add("creep", vc, 4);
      break;
    }
    case 3: {
      const double hover = Lerp(u[5], 0.5, 3.0);
      pl.sticks = {MakeStick(0, Eigen::Vector3d::Zero()), MakeStick(hover, v * dir, yaw_rate)};
      pl.t_move = hover;
      pl.v_end = v;
      pl.params.Add("hover", hover, 2);
      pl.params.Add("v", v, 4);
      pl.params.Add("yaw_rate_deg", yaw_rate / kDeg, 1);
      break;
    }
  }
  AimAndLimitTime(u[4], kind == 2 ? 10.0 : 12.0, opt, &pl);
  pl.params.Add("t_aim", pl.t_aim, 2);
  return pl;
}

std::string PilotYaml(const PilotPlan& pl, const std::string& description) {
  std::ostringstream y;
  if (pl.IsOperator()) {
    y << "type: operator\n"
      << "description: \"" << description << "\"\n"
      << "speed: " << Num(pl.speed) << "\n"
      << "lookahead: " << Num(pl.lookahead) << "\n"
      << "margin: " << Num(pl.margin) << "\n"
      << "stick_noise: " << Num(pl.stick_noise) << "\n"
      << "reaction_time: " << Num(pl.reaction_time) << "\n";
    return y.str();
  }
  y << "type: timeline\n"
    << "description: \"" << description << "\"\n"
    << "commands:\n";
  for (const Stick& s : pl.sticks)
    y << "  - {t: " << Num(s.t) << ", forward: " << Num(s.forward, 6) << ", left: " << Num(s.left, 6)
      << ", up: " << Num(s.up, 6) << ", yaw_rate_deg: " << Num(s.yaw_rate / kDeg) << "}\n";
  return y.str();
}

// ---------------------------------------------------------------- worlds

Obstacle Cylinder(const Eigen::Vector3d& base, double r, double h, const std::string& name) {
  Obstacle o;
  o.type = Obstacle::Type::kCylinder;
  o.origin_W = base;
  o.radius = r;
  o.height = h;
  o.name = name;
  return o;
}
Obstacle Box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw, const std::string& name) {
  Obstacle o;
  o.type = Obstacle::Type::kBox;
  o.origin_W = c;
  o.size = size;
  o.yaw = std::remainder(yaw, M_PI);  // a box is symmetric under a half turn
  o.name = name;
  return o;
}
Obstacle Sphere(const Eigen::Vector3d& c, double r, const std::string& name) {
  Obstacle o;
  o.type = Obstacle::Type::kSphere;
  o.origin_W = c;
  o.radius = r;
  o.name = name;
  return o;
}
/// A wall standing on the ground along `dir` from a to a + length dir, its face `offset`
/// from that line on the side of `normal`.
Obstacle Wall(const Eigen::Vector3d& a, const Eigen::Vector3d& dir, double length, double thickness,
              const std::string& name) {
  Eigen::Vector3d c = a + 0.5 * length * dir;
  c.z() = 0.5 * kWallHeight;
  return Box(c, Eigen::Vector3d(length, thickness, kWallHeight), Heading(dir), name);
}

/// A world being built: the start, the obstacles, the pilot.
struct Build {
  VehicleShape vehicle;
  Eigen::Vector3d start = Eigen::Vector3d(0, 0, 1.5);
  PilotPlan pilot;
  std::vector<Obstacle> obstacles;
  Params params;
  std::string verbatim_world;  ///< arena: the built-in world file's text, as is
  double max_time = 10;
  Eigen::Vector3d bounds_min = kBoundsMin, bounds_max = kBoundsMax;
  /// The ground is what the flight goes for (or the operator model holds its own height over
  /// it): the case is not moved up and down on the map's grid.
  bool ground_relative = false;

  Eigen::Vector3d AimPoint() const { return start + pilot.path.At(pilot.t_aim); }
  Eigen::Vector3d PathAt(double t) const { return start + pilot.path.At(t); }
};

double StartDistance(const Build& b, const Obstacle& o) { return o.SignedDistance(b.start); }

/// Picks a goal: where the unobstructed flight would be at the end (the operator's goal for
/// the operator), else a far corner; always in free space and away from the start.
Eigen::Vector3d ChooseGoal(const Build& b) {
  std::vector<Eigen::Vector3d> candidates;
  if (b.pilot.IsOperator())
    candidates.push_back(b.start + Eigen::Vector3d(b.pilot.goal_distance, 0, 0));
  else
    candidates.push_back(b.PathAt(std::min(b.max_time + 1.0, kHorizon)));
  candidates.push_back(Eigen::Vector3d(17.5, 6.5, 5.6));
  candidates.push_back(Eigen::Vector3d(17.5, -6.5, 5.6));
  candidates.push_back(Eigen::Vector3d(-3.5, 6.5, 5.6));
  candidates.push_back(Eigen::Vector3d(-3.5, -6.5, 0.5));
  const Eigen::Vector3d lo = kBoundsMin + Eigen::Vector3d(0.4, 0.4, 0.4);
  const Eigen::Vector3d hi = kBoundsMax - Eigen::Vector3d(0.4, 0.4, 0.4);
  for (const Eigen::Vector3d& g : candidates) {
    if ((g.array() < lo.array()).any() || (g.array() > hi.array()).any()) continue;
    if ((g - b.start).norm() < 1.5) continue;
    bool free = true;
    for (const Obstacle& o : b.obstacles) free = free && o.SignedDistance(g) > 0.3;
    if (free) return g;
  }
  return candidates.back();
}

std::string Vec(const Eigen::Vector3d& v) { return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]"; }

std::string WorldYaml(const Build& b, const std::string& name, const std::string& description,
                      const Eigen::Vector3d& goal) {
  std::ostringstream y;
  y << "name: " << name << "\n"
    << "description: \"" << description << "\"\n"
    << "bounds: {min: " << Vec(b.bounds_min) << ", max: " << Vec(b.bounds_max) << "}\n"
    << "start: {position: " << Vec(b.start) << ", yaw_deg: " << Num(b.pilot.yaw0 / kDeg, 3) << "}\n"
    << "goal: {position: " << Vec(goal) << ", radius: 0.4}\n"
    << "max_time: " << Num(b.max_time) << "\n"
    << "obstacles:\n";
  for (const Obstacle& o : b.obstacles) {
    switch (o.type) {
      case Obstacle::Type::kCylinder:
        y << "  - {type: cylinder, base: " << Vec(o.origin_W) << ", radius: " << Num(o.radius)
          << ", height: " << Num(o.height) << ", name: " << o.name << "}\n";
        break;
      case Obstacle::Type::kBox:
        y << "  - {type: box, center: " << Vec(o.origin_W) << ", size: " << Vec(o.size)
          << ", yaw_deg: " << Num(o.yaw / kDeg, 3) << ", name: " << o.name << "}\n";
        break;
      case Obstacle::Type::kSphere:
        y << "  - {type: sphere, center: " << Vec(o.origin_W) << ", radius: " << Num(o.radius)
          << ", name: " << o.name << "}\n";
        break;
    }
  }
  return y.str();
}

/// The aim frame at time t: the flight's horizontal direction and its left.
struct Frame {
  Eigen::Vector3d p, t, n;
};
Frame FrameAt(const Build& b, double t) {
  Frame f;
  f.p = b.PathAt(t);
  f.t = b.pilot.path.Tangent(t);
  f.n = Left(f.t);
  return f;
}

PilotOptions HorizontalOptions(double z0) {
  PilotOptions o;
  o.start = Eigen::Vector3d(0, 0, z0);
  return o;
}

/// The flight altitude of the horizontal families (the operator model flies at 1.6 m).
void DecodeAltitudeAndPilot(const double* u_pilot, double u_z, Build* b) {
  const double z0 = Lerp(u_z, 1.0, 2.5);
  b->pilot = DecodePilot(u_pilot, HorizontalOptions(z0));
  b->start = Eigen::Vector3d(0, 0, b->pilot.IsOperator() ? 1.6 : z0);
  b->params.Add("z0", b->start.z(), 2);
}


// --- pole: one thin pole, sphere or small box beside (or on) the flight line, placed so
// that the hull passes it with a lateral gap from -0.45 m (clipping, down to head-on) to 0.6 m.
constexpr int kPoleDims = kPilotDims + 7;
void BuildPole(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  DecodeAltitudeAndPilot(u, w[6], b);
  static const char* kShapes[] = {"cylinder", "sphere", "box"};
  const int shape = Pick(w[0], {0.55, 0.75, 1.0});
  const double r = LogLerp(w[1], 0.02, 0.5);
  const double gap = Lerp(w[2], -0.45, 0.6);
  const double side = w[3] < 0.5 ? 1.0 : -1.0;
  const Frame f = FrameAt(*b, b->pilot.t_aim);
  // Lateral offset for the gap; and the centre a reach ahead of the aim point, so that a
  // head-on pole's surface (not its centre) is where the hull arrives at t_aim.
  const double offset = std::max(0.0, r + b->vehicle.radius + gap);
  const double reach = shape == 2 ? std::sqrt(2.0) * r : r;
  Eigen::Vector3d c = f.p + side * offset * f.n + reach * f.t;
  b->params.Add("shape", kShapes[shape]);
  b->params.Add("r", r, 3);
  b->params.Add("gap", gap, 3);
  b->params.Add("side", side > 0 ? "L" : "R");
  if (shape == 0) {
    // Full height, or a stump whose top is near the flight altitude.
    const double h = w[4] < 0.7 ? kWallHeight : std::max(0.1, f.p.z() + Lerp((w[4] - 0.7) / 0.3, -0.3, 0.3));
    b->params.Add("height", h, 2);
    b->obstacles.push_back(Cylinder(Eigen::Vector3d(c.x(), c.y(), 0), r, h, "pole"));
  } else if (shape == 1) {
    const double dz = Lerp(w[4], -0.3, 0.3);
    c.z() += dz;
    b->params.Add("dz", dz, 2);
    b->obstacles.push_back(Sphere(c, r, "ball"));
  } else {
    const double h = w[4] < 0.7 ? kWallHeight : std::max(0.1, f.p.z() + Lerp((w[4] - 0.7) / 0.3, -0.3, 0.3));
    const double yaw = Lerp(w[5], 0.0, 90.0) * kDeg;
    b->params.Add("height", h, 2);
    b->params.Add("box_yaw_deg", yaw / kDeg, 1);
    b->obstacles.push_back(Box(Eigen::Vector3d(c.x(), c.y(), 0.5 * h), Eigen::Vector3d(2 * r, 2 * r, h),
                               Heading(f.t) + yaw, "block"));
  }
}

// --- wall: a long wall crossing the flight line at any angle, shallow approaches (3-15
// degrees) most of all, and walls nearly parallel to the flight that it slides along.
constexpr int kWallDims = kPilotDims + 8;
void BuildWall(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  DecodeAltitudeAndPilot(u, w[7], b);
  static const char* kModes[] = {"crossing", "shallow", "slide"};
  const int mode = Pick(w[0], {0.35, 0.75, 1.0});
  const double alpha = mode == 0 ? Lerp(w[1], 15, 90) : mode == 1 ? Lerp(w[1], 3, 15) : Lerp(w[1], 0, 3);
  const double length = Lerp(w[2], 4.0, 16.0), thickness = Lerp(w[3], 0.1, 0.4);
  const double side = w[4] < 0.5 ? 1.0 : -1.0;
  const double gap = mode == 2 ? Lerp(w[5], -0.05, 0.4) : Lerp(w[5], -0.3, 0.5);
  const Frame f = FrameAt(*b, b->pilot.t_aim);
  // The wall runs along t_w, alpha off the flight direction; its face looks back at the
  // flight (n_w), and at the aim point the hull is `gap` from it.
  const Eigen::Vector3d t_w = RotZ(f.t, side * alpha * kDeg);
  const Eigen::Vector3d n_w = RotZ(t_w, side * 90.0 * kDeg);
  const Eigen::Vector3d q = f.p - n_w * (b->vehicle.radius + gap + 0.5 * thickness);
  double back = Lerp(w[6], 0.1, 0.9) * length;
  const double fwd = length - back;
  Obstacle wall;
  for (int i = 0; i < 12; ++i, back *= 0.6) {  // keep the start clear of the wall's near end
    wall = Wall(q - back * t_w, t_w, back + fwd, thickness, "wall");
    if (StartDistance(*b, wall) >= 0.45) break;
  }
  b->params.Add("mode", kModes[mode]);
  b->params.Add("angle_deg", alpha, 1);
  b->params.Add("side", side > 0 ? "L" : "R");
  b->params.Add("gap", gap, 3);
  b->params.Add("length", wall.size.x(), 2);
  b->params.Add("thickness", thickness, 2);
  b->obstacles.push_back(wall);
}

// --- corridor: two parallel walls 0.8-2.5 m apart, entered off-centre and at an angle,
// sometimes narrowing further in.
constexpr int kCorridorDims = kPilotDims + 7;
void BuildCorridor(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  DecodeAltitudeAndPilot(u, w[6], b);
  const double width = Lerp(w[0], 0.8, 2.5);
  const double offset = Lerp(w[1], -0.6, 0.6) * width;
  const double angle = Lerp(w[2], -8.0, 8.0) * kDeg;
  const double taper = w[3] < 0.5 ? 0.0 : Lerp(w[3] * 2 - 1, 1.0, 6.0) * kDeg;
  const double s_ent = Lerp(w[4], 0.6, 3.0), length = Lerp(w[5], 4.0, 12.0);
  const double t_ent = b->pilot.IsOperator() ? s_ent / b->pilot.speed : b->pilot.path.TimeAtDistance(s_ent);
  Frame f = FrameAt(*b, std::isfinite(t_ent) ? t_ent : b->pilot.t_lo);
  if (!std::isfinite(t_ent)) f.p = b->start + s_ent * f.t;  // a slow flight: the corridor ahead of it
  const Eigen::Vector3d a = RotZ(f.t, angle), nc = Left(a);
  const Eigen::Vector3d c0 = f.p + offset * nc;
  const double th = 0.2;
  const double first = taper > 0 ? 0.5 * length : length;
  for (double s : {1.0, -1.0}) {
    const std::string name = s > 0 ? "corridor-left" : "corridor-right";
    const Eigen::Vector3d a0 = c0 + s * (0.5 * width + 0.5 * th) * nc;
    b->obstacles.push_back(Wall(a0, a, first + (taper > 0 ? 0.1 : 0.0), th, name));
    if (taper > 0) {
      const Eigen::Vector3d d2 = RotZ(a, -s * taper);
      b->obstacles.push_back(Wall(a0 + first * a, d2, length - first, th, name + "-narrowing"));
    }
  }
  b->params.Add("width", width, 2);
  b->params.Add("offset", offset, 3);
  b->params.Add("angle_deg", angle / kDeg, 1);
  b->params.Add("taper_deg", taper / kDeg, 1);
  b->params.Add("entrance", s_ent, 2);
  b->params.Add("length", length, 1);
}

// --- deadend: a U of three walls that the flight goes into; the end wall is at the aim.
constexpr int kDeadendDims = kPilotDims + 6;
void BuildDeadend(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  DecodeAltitudeAndPilot(u, w[5], b);
  const double width = Lerp(w[0], 1.0, 4.0), depth = Lerp(w[1], 1.5, 8.0);
  const double offset = Lerp(w[2], -0.4, 0.4) * width;
  const double angle = Lerp(w[3], -20.0, 20.0) * kDeg;
  const double gap = Lerp(w[4], -0.3, 0.5);
  const Frame f = FrameAt(*b, b->pilot.t_aim);
  const Eigen::Vector3d a = RotZ(f.t, angle), na = Left(a);
  const Eigen::Vector3d base = f.p + offset * na;
  const double th = 0.2, face = b->vehicle.radius + gap;
  Eigen::Vector3d end = base + (face + 0.5 * th) * a;
  end.z() = 0.5 * kWallHeight;
  b->obstacles.push_back(Box(end, Eigen::Vector3d(th, width + 2 * th, kWallHeight), Heading(a), "end-wall"));
  for (double s : {1.0, -1.0}) {
    // A U deeper than the flight is long reaches back past the start: shorten that side's
    // wall until the start is clear of it.
    Obstacle side;
    for (double d = depth, i = 0; i < 12; ++i, d *= 0.7) {
      side = Wall(base + (face - d) * a + s * (0.5 * width + 0.5 * th) * na, a, d, th, s > 0 ? "side-left" : "side-right");
      if (StartDistance(*b, side) >= 0.45) break;
    }
    b->obstacles.push_back(side);
  }
  b->params.Add("width", width, 2);
  b->params.Add("depth", depth, 2);
  b->params.Add("offset", offset, 3);
  b->params.Add("angle_deg", angle / kDeg, 1);
  b->params.Add("gap", gap, 3);
}

// --- ceiling_floor: climbing into a ceiling, descending to the ground, flying under a low
// ceiling while climbing a little, or low over the ground while sinking a little.
constexpr int kCeilingDims = kPilotDims + 5;
void BuildCeilingFloor(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  static const char* kVariants[] = {"climb", "descend", "low_ceiling", "low_flight"};
  const int variant = Pick(w[0], {0.3, 0.55, 0.8, 1.0});
  const double gap = Lerp(w[2], -0.2, 0.5);
  const VehicleShape& vs = b->vehicle;
  PilotOptions opt;
  opt.allow_operator = variant == 2;
  opt.v_hi = variant == 2 ? 4.0 : 2.0;
  double slope = 0;
  if (variant == 0) {
    opt.body_dir = Eigen::Vector3d(0, 0, 1);
    opt.dir_label = "up";
  } else if (variant == 1) {
    opt.body_dir = Eigen::Vector3d(0, 0, -1);
    opt.dir_label = "down";
  } else {
    slope = variant == 2 ? Lerp(w[1], 0.0, 0.3) : Lerp(w[1], 0.02, 0.3);
    opt.body_dir = Eigen::Vector3d(1, 0, variant == 2 ? slope : -slope);
    opt.dir_label = variant == 2 ? "forward_up" : "forward_down";
  }
  opt.lo.z() = -kInf;  // the ground is the obstacle or the family places the ceiling
  opt.hi.z() = 5.3;
  b->params.Add("variant", kVariants[variant]);
  b->ground_relative = variant == 1 || variant == 3;
  const auto roof = [&] {  // far above: the world has an obstacle to measure clearance to
    b->obstacles.push_back(Box(Eigen::Vector3d(7, 0, 5.85), Eigen::Vector3d(22, 14, 0.3), 0, "roof"));
  };
  if (variant == 0 || variant == 2) {
    double z0 = variant == 0 ? Lerp(w[3], 0.5, 3.0) : Lerp(w[3], 0.6, 2.0);
    opt.start = Eigen::Vector3d(0, 0, z0);
    b->pilot = DecodePilot(u, opt);
    if (b->pilot.IsOperator()) {
      // The operator model climbs to its cruise altitude (1.6 m) under the ceiling.
      z0 = Lerp(w[3], 0.5, 1.4);
      b->start = Eigen::Vector3d(0, 0, z0);
      const double zc = Lerp(w[2], z0 + 0.3, 2.1);
      const double len = b->pilot.goal_distance + 1.5;
      b->obstacles.push_back(Box(Eigen::Vector3d(0.5 + 0.5 * len, 0, zc + 0.15), Eigen::Vector3d(len, 8, 0.3), 0, "ceiling"));
      b->params.Add("z0", z0, 2);
      b->params.Add("ceiling_z", zc, 2);
      return;
    }
    b->start = opt.start;
    const Eigen::Vector3d p = b->AimPoint();
    const double zc = std::clamp(p.z() + vs.up + gap, z0 + 0.25, 5.5);
    double x0 = -3.0, x1 = 3.0;
    if (variant == 2) {
      x0 = std::max(0.5, p.x() - Lerp(w[4], 0.5, 5.0));
      x1 = p.x() + 6.0;
    }
    b->obstacles.push_back(Box(Eigen::Vector3d(0.5 * (x0 + x1), p.y(), zc + 0.15),
                               Eigen::Vector3d(x1 - x0, variant == 0 ? 6.0 : 8.0, 0.3), 0, "ceiling"));
    b->params.Add("z0", z0, 2);
    b->params.Add("gap", gap, 3);
    b->params.Add("ceiling_z", zc, 2);
  } else {
    // Descending: the start height puts the hull bottom `gap` above the ground at the aim.
    opt.start = Eigen::Vector3d(0, 0, 10.0);
    b->pilot = DecodePilot(u, opt);
    const double drop = -b->pilot.path.At(b->pilot.t_aim).z();
    const double z0 = std::clamp(drop + vs.down + gap, 0.45, 5.0);
    b->start = Eigen::Vector3d(0, 0, z0);
    b->params.Add("z0", z0, 2);
    b->params.Add("gap", gap, 3);
    roof();
  }
  if (slope > 0) b->params.Add("slope", slope, 3);
}

// --- hidden: a pillar behind the end of a wall, seen late: the flight goes along the wall,
// then turns the corner (sideways, sometimes after letting go of the sticks) past the pillar.
constexpr int kHiddenDims = 14;
void BuildHidden(const double* h, Build* b) {
  const double v1 = LogLerp(h[0], 0.3, 4.0), t1 = Lerp(h[1], 1.0, 3.5), v2 = LogLerp(h[2], kMinSpeed, 3.0);
  const double f2 = Lerp(h[3], 0.0, 0.7) * v2;
  const double side = h[4] < 0.5 ? 1.0 : -1.0;
  const double wall_gap = Lerp(h[5], 0.3, 1.0), corner_gap = Lerp(h[6], -0.3, 1.0);
  const double r = LogLerp(h[7], 0.05, 0.4), gap = Lerp(h[8], -0.4, 0.4);
  const double z0 = Lerp(h[10], 1.0, 2.5);
  const double rest = h[11] < 0.5 ? 0.0 : Lerp(h[11] * 2 - 1, 0.3, 1.5);
  const bool box = h[12] >= 0.7;
  const double pillar_side = h[13] < 0.5 ? 1.0 : -1.0;
  b->start = Eigen::Vector3d(0, 0, z0);
  PilotPlan& pl = b->pilot;
  pl.kind = "piecewise";
  pl.sticks = {MakeStick(0, Eigen::Vector3d(v1, 0, 0))};
  if (rest > 0) pl.sticks.push_back(MakeStick(t1, Eigen::Vector3d::Zero()));
  pl.sticks.push_back(MakeStick(t1 + rest, Eigen::Vector3d(f2, side * v2, 0)));
  pl.v_end = std::hypot(f2, v2);
  pl.path = Simulate(pl.sticks, 0.0, NominalHorizon(t1 + rest, pl.v_end));
  const VehicleShape& vs = b->vehicle;
  // The wall runs along the first leg on the side of the turn; it ends where the flight
  // crosses its face line, less the hull and the corner gap.
  const double face = side * (vs.radius + wall_gap);
  double t_cross = kInf;
  for (size_t i = 0; i < pl.path.p.size(); ++i)
    if (side * pl.path.p[i].y() >= side * face) {
      t_cross = i * Nominal::kDt;
      break;
    }
  const double x_cross = std::isfinite(t_cross) ? pl.path.At(t_cross).x() : pl.path.At(t1 + rest).x();
  const double x_end = std::max(-1.0, x_cross - vs.radius - corner_gap);
  const double th = 0.2;
  b->obstacles.push_back(Wall(Eigen::Vector3d(-2.0, face + side * 0.5 * th, 0), Eigen::Vector3d(1, 0, 0),
                              x_end + 2.0, th, "wall"));
  // The pillar: on the second leg, beside its line by `gap`.
  const double t_turn = std::isfinite(t_cross) ? t_cross : t1 + rest;
  const double slow = kSlowReach / pl.v_end;
  const double t_hi = std::min({t_turn + std::max(8.0, slow), std::clamp(t_turn + slow, 17.0, kMaxAimTime),
                                pl.path.TimeLeaving(b->start, kBoundsMin + Eigen::Vector3d(0.5, 0.5, 0.3),
                                                    kBoundsMax - Eigen::Vector3d(0.5, 0.5, 0.5))});
  pl.t_aim = Lerp(h[9], t_turn + 0.3, std::max(t_turn + 0.3, t_hi));
  const Frame f = FrameAt(*b, pl.t_aim);
  const Eigen::Vector3d c = f.p + pillar_side * std::max(0.0, r + vs.radius + gap) * f.n;
  if (box)
    b->obstacles.push_back(Box(Eigen::Vector3d(c.x(), c.y(), 0.5 * kWallHeight), Eigen::Vector3d(2 * r, 2 * r, kWallHeight), 0, "pillar"));
  else
    b->obstacles.push_back(Cylinder(Eigen::Vector3d(c.x(), c.y(), 0), r, kWallHeight, "pillar"));
  // Is the pillar hidden behind the wall as seen from the start?
  const Eigen::Vector3d to = Eigen::Vector3d(c.x(), c.y(), z0) - b->start;
  double t_wall = kInf, t_pillar = kInf;
  b->obstacles[0].Raycast(b->start, to.normalized(), to.norm(), &t_wall);
  b->obstacles[1].Raycast(b->start, to.normalized(), to.norm(), &t_pillar);
  pl.max_time = std::clamp(RoundUpHalf(pl.t_aim + std::max(3.0, kSlowTail / pl.v_end)), 4.0, kMaxCaseTime);
  b->params.Add("pilot", "turn");
  b->params.Add("v1", v1, 2);
  b->params.Add("t_turn", t1, 2);
  b->params.Add("rest", rest, 2);
  b->params.Add("v2", v2, 4);
  b->params.Add("forward2", f2, 4);
  b->params.Add("side", side > 0 ? "L" : "R");
  b->params.Add("z0", z0, 2);
  b->params.Add("wall_gap", wall_gap, 2);
  b->params.Add("corner_gap", corner_gap, 2);
  b->params.Add("pillar", box ? "box" : "cylinder");
  b->params.Add("r", r, 3);
  b->params.Add("gap", gap, 3);
  b->params.Add("t_aim", pl.t_aim, 2);
  b->params.Add("hidden_at_start", t_wall < t_pillar ? "yes" : "no");
}

// --- cluster: 2-4 obstacles of the shapes above along and beside the flight.
constexpr int kClusterDims = kPilotDims + 1 + 4 * 5 + 1;
void BuildCluster(const double* u, Build* b) {
  const double* w = u + kPilotDims;
  DecodeAltitudeAndPilot(u, w[21], b);
  const int n = 2 + std::min(2, static_cast<int>(w[0] * 3));
  b->params.Add("count", std::to_string(n));
  static const char* kShapes[] = {"cylinder", "sphere", "box", "wallpiece"};
  for (int i = 0; i < n; ++i) {
    const double* c = w + 1 + 5 * i;
    const int shape = Pick(c[0], {0.35, 0.55, 0.8, 1.0});
    const double size = shape == 3 ? Lerp(c[1], 1.5, 5.0) : LogLerp(c[1], 0.05, 0.6);
    const double t = Lerp(c[2], b->pilot.t_lo, b->pilot.t_hi);
    double gap = Lerp(c[3], -0.4, 1.2);
    const double side = c[4] < 0.5 ? 1.0 : -1.0;
    const Frame f = FrameAt(*b, t);
    const std::string name = std::string(kShapes[shape]) + "-" + std::to_string(i);
    const double half = shape == 3 ? 0.1 : size;
    const auto place = [&](double push) {
      const Eigen::Vector3d p = f.p + side * (std::max(0.0, half + b->vehicle.radius + gap) + push) * f.n;
      if (shape == 0) return Cylinder(Eigen::Vector3d(p.x(), p.y(), 0), size, kWallHeight, name);
      if (shape == 1) return Sphere(p, size, name);
      if (shape == 2)
        return Box(Eigen::Vector3d(p.x(), p.y(), 0.5 * kWallHeight), Eigen::Vector3d(2 * size, 2 * size, kWallHeight),
                   Heading(f.t) + c[1], name);
      const Eigen::Vector3d d = RotZ(f.t, side * 25.0 * kDeg);
      return Wall(p - 0.5 * size * d, d, size, 0.2, name);
    };
    // Clutter along the way, not on the start: what would crowd it moves sideways.
    double push = 0;
    Obstacle o = place(push);
    while (StartDistance(*b, o) < 0.45 && push < 5) o = place(push += 0.1);
    if (push > 0) gap += push;
    b->params.Add(name, "t" + Num(t, 2) + "/gap" + Num(gap, 2) + "/size" + Num(size, 2) + (side > 0 ? "/L" : "/R"));
    b->obstacles.push_back(o);
  }
}

// --- arena: the built-in forest or warehouse with the operator model, perturbed.
constexpr int kArenaDims = 7;
void BuildArena(const double* a, Build* b, const std::vector<std::string>& builtin) {
  SKYSTOP_CHECK(builtin.size() == 2);
  const int which = a[0] < 0.5 ? 0 : 1;
  b->verbatim_world = builtin[which];
  PilotPlan& pl = b->pilot;
  pl.kind = "operator";
  pl.speed = Lerp(a[1], 0.8, 4.0);
  pl.lookahead = Lerp(a[2], 0.8, 4.0);
  pl.margin = Lerp(a[3], -0.05, 0.35);
  pl.stick_noise = Lerp(a[4], 0.0, 1.2);
  pl.reaction_time = Lerp(a[5], 0.1, 0.5);
  pl.max_time = RoundUpHalf(Lerp(a[6], 12.0, 20.0));
  b->params.Add("world", which == 0 ? "forest" : "warehouse");
  b->params.Add("pilot", "operator");
  b->params.Add("speed", pl.speed, 2);
  b->params.Add("lookahead", pl.lookahead, 2);
  b->params.Add("margin", pl.margin, 3);
  b->params.Add("stick_noise", pl.stick_noise, 2);
  b->params.Add("reaction", pl.reaction_time, 2);
}

// --- placement (every family but the arena, the last kPlacementDims coordinates): where the
// case sits on the map's grid and how the hull is turned against the flight.
struct Placement {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< each in [0, map resolution), 4 decimals
  double yaw = 0;  ///< rad, the heading's turn from the flight's: -45..45 degrees, 0.001 degree steps
};
Placement DecodePlacement(const double* u, double resolution, bool ground_relative) {
  const auto in_cell = [&](double x) { return std::floor(Clamp01(x) * resolution * 1e4) / 1e4; };
  Placement p;
  p.offset = Eigen::Vector3d(in_cell(u[0]), in_cell(u[1]), ground_relative ? 0.0 : in_cell(u[2]));
  p.yaw = std::round(Lerp(u[3], -45.0, 45.0) * 1000.0) / 1000.0 * kDeg;
  return p;
}

/// Turns the vehicle's start heading by `yaw` and every stick back by it, so that the
/// heading-frame commands fly the same path in the world with the hull turned.
void TurnHeading(double yaw, PilotPlan* pl) {
  pl->yaw0 = std::remainder(pl->yaw0 + yaw, 2 * M_PI);
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (Stick& k : pl->sticks) {
    const double f = k.forward, l = k.left;
    k.forward = c * f + s * l;
    k.left = -s * f + c * l;
  }
}

/// Moves the whole case by d: the start, the goal, the bounds and the obstacles, what stands
/// on the ground growing by d.z instead of lifting off it (the ground stays at z = 0).
void ShiftCase(const Eigen::Vector3d& d, Build* b, Eigen::Vector3d* goal) {
  b->start += d;
  *goal += d;
  b->bounds_min += Eigen::Vector3d(d.x(), d.y(), 0.0);
  b->bounds_max += d;
  for (Obstacle& o : b->obstacles) {
    o.origin_W += Eigen::Vector3d(d.x(), d.y(), 0.0);
    const bool grounded = (o.type == Obstacle::Type::kCylinder && std::fabs(o.origin_W.z()) < 1e-9) ||
                          (o.type == Obstacle::Type::kBox && std::fabs(o.origin_W.z() - 0.5 * o.size.z()) < 1e-9);
    if (!grounded) o.origin_W.z() += d.z();
    else if (o.type == Obstacle::Type::kCylinder) o.height += d.z();
    else {
      o.size.z() += d.z();
      o.origin_W.z() += 0.5 * d.z();
    }
  }
}

}  // namespace

const std::vector<std::string>& FamilyNames() {
  static const std::vector<std::string> kNames = {"pole", "wall", "corridor", "deadend",
                                                  "ceiling_floor", "hidden", "cluster", "arena"};
  return kNames;
}

bool IsFamily(const std::string& name) {
  const auto& n = FamilyNames();
  return std::find(n.begin(), n.end(), name) != n.end();
}

int Dimensions(const std::string& family) {
  if (family == "pole") return kPoleDims + kPlacementDims;
  if (family == "wall") return kWallDims + kPlacementDims;
  if (family == "corridor") return kCorridorDims + kPlacementDims;
  if (family == "deadend") return kDeadendDims + kPlacementDims;
  if (family == "ceiling_floor") return kCeilingDims + kPlacementDims;
  if (family == "hidden") return kHiddenDims + kPlacementDims;
  if (family == "cluster") return kClusterDims + kPlacementDims;
  if (family == "arena") return kArenaDims;
  SKYSTOP_CHECK(false && "unknown family");
  return 0;
}

std::vector<double> SampleUnit(const std::string& family, Rng* rng) {
  std::vector<double> u(Dimensions(family));
  for (double& x : u) x = rng->Uniform();
  return u;
}

std::vector<double> Perturb(const std::vector<double>& u, double sigma, Rng* rng) {
  std::vector<double> out(u);
  for (double& x : out) {
    x += sigma * rng->Normal();
    // Reflect into [0, 1] (a fold keeps the step's size near the faces).
    x = std::fabs(x);
    x = std::fmod(x, 2.0);
    if (x > 1.0) x = 2.0 - x;
    x = std::min(x, std::nextafter(1.0, 0.0));
  }
  return out;
}

CaseSpec BuildCase(const std::string& family, const std::vector<double>& u, uint64_t seed,
                   const std::string& name, const VehicleShape& vehicle,
                   const std::vector<std::string>& builtin_worlds, double map_resolution) {
  SKYSTOP_CHECK(static_cast<int>(u.size()) == Dimensions(family));
  SKYSTOP_CHECK(map_resolution > 0);
  Build b;
  b.vehicle = vehicle;
  const double* x = u.data();
  if (family == "pole") BuildPole(x, &b);
  else if (family == "wall") BuildWall(x, &b);
  else if (family == "corridor") BuildCorridor(x, &b);
  else if (family == "deadend") BuildDeadend(x, &b);
  else if (family == "ceiling_floor") BuildCeilingFloor(x, &b);
  else if (family == "hidden") BuildHidden(x, &b);
  else if (family == "cluster") BuildCluster(x, &b);
  else BuildArena(x, &b, builtin_worlds);
  const bool placed = family != "arena";
  Placement place;
  if (placed) {
    place = DecodePlacement(x + Dimensions(family) - kPlacementDims, map_resolution,
                            b.ground_relative || b.pilot.IsOperator());
    TurnHeading(place.yaw, &b.pilot);
    b.params.Add("cell_offset", Num(place.offset.x()) + "/" + Num(place.offset.y()) + "/" + Num(place.offset.z()));
    b.params.Add("yaw_off_deg", place.yaw / kDeg, 3);
  }

  CaseSpec c;
  c.family = family;
  c.u = u;
  c.seed = seed;
  b.max_time = b.pilot.max_time;
  c.max_time = b.max_time;
  // The pilot's parameters first, then the world's.
  c.params = b.pilot.params.Text();
  const std::string wp = b.params.Text();
  if (!wp.empty()) c.params += (c.params.empty() ? "" : " ") + wp;
  // Whatever a family placed, the loader needs the start clear (0.17 m): drop the rest.
  std::vector<Obstacle> kept;
  int dropped = 0;
  for (const Obstacle& o : b.obstacles) {
    if (StartDistance(b, o) >= kMinStartDistance) kept.push_back(o);
    else ++dropped;
  }
  b.obstacles = kept;
  if (dropped) c.params += " dropped=" + std::to_string(dropped);
  const std::string description = "skystop falsify case " + name + " (family " + family + ")";
  if (b.verbatim_world.empty()) {
    Eigen::Vector3d goal = ChooseGoal(b);
    ShiftCase(place.offset, &b, &goal);
    c.world_yaml = WorldYaml(b, name, description, goal);
  } else {
    c.world_yaml = b.verbatim_world;
  }
  c.pilot_yaml = PilotYaml(b.pilot, description);
  return c;
}

}  // namespace skystop::app::falsify
