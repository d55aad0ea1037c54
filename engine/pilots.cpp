#include "engine/pilots.h"

#include "engine/angles.h"
#include "engine/assets.h"
#include "engine/errors.h"
#include "engine/guidance.h"
#include "engine/param_table.h"
#include "safety/random.h"
#include "engine/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

namespace skystop {
namespace {

constexpr double kDeg = M_PI / 180.0;


// ---------------------------------------------------------------- timeline

/// Raw stick inputs: each entry holds from its t until the next entry.
class TimelinePilot final : public Pilot {
 public:
  struct Entry {
    double t;
    StickCommand cmd;
  };
  explicit TimelinePilot(std::vector<Entry> entries) : entries_(std::move(entries)) {}
  std::string Kind() const override { return "timeline"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<TimelinePilot>(*this); }
  StickCommand Command(const PilotView& view) override {
    while (next_ < entries_.size() && entries_[next_].t <= view.t + 1e-9) ++next_;
    return next_ == 0 ? StickCommand() : entries_[next_ - 1].cmd;
  }

 private:
  std::vector<Entry> entries_;
  size_t next_ = 0;
};

/// The most entries a timeline (or a takeover) may hold: one per control step of a 10-minute flight.
constexpr size_t kMaxTimelineEntries = 150000;

/// A `commands` list (timeline pilots and takeovers): times >= t_min, in increasing order.
std::vector<TimelinePilot::Entry> ReadCommands(const YamlReader& list, double t_min) {
  std::vector<TimelinePilot::Entry> entries;
  double last_t = t_min;
  // Counted before any entry is read (a 1 M-entry timeline took 20 s and 2.5 GB).
  if (list.Size() > kMaxTimelineEntries)
    list.FailHere("expected at most " + std::to_string(kMaxTimelineEntries) + " commands, got " +
                  std::to_string(list.Size()));
  for (size_t i = 0; i < list.Size(); ++i) {
    const YamlReader e = list.At(i);
    e.RequireKeys({"t", "forward", "left", "up", "yaw_rate_deg"});
    TimelinePilot::Entry en;
    en.t = e.Number("t");
    if (en.t < t_min) e.Fail("t", t_min == 0 ? "expected a time >= 0" : "expected a time >= the takeover's at");
    if (en.t < last_t) e.Fail("t", "expected times in increasing order");
    last_t = en.t;
    en.cmd.forward = e.Number("forward", 0.0);
    en.cmd.left = e.Number("left", 0.0);
    en.cmd.up = e.Number("up", 0.0);
    en.cmd.yaw_rate = e.Number("yaw_rate_deg", 0.0) * kDeg;
    entries.push_back(en);
  }
  return entries;
}

std::unique_ptr<Pilot> LoadTimeline(const YamlReader& r) {
  r.RequireKeys({"type", "commands", "description", "takeover"});
  return std::make_unique<TimelinePilot>(ReadCommands(r.Child("commands"), 0.0));
}

// ---------------------------------------------------------------- takeover

/// Any pilot until `at`, then raw stick inputs (a pilot file's `takeover` block: how a
/// falsifier branch that took the sticks from the middle of a flight is written down).
class TakeoverPilot final : public Pilot {
 public:
  TakeoverPilot(std::unique_ptr<Pilot> base, double at, TimelinePilot then)
      : base_(std::move(base)), at_(at), then_(std::move(then)) {}
  TakeoverPilot(const TakeoverPilot& o) : base_(o.base_->Clone()), at_(o.at_), then_(o.then_) {}
  std::string Kind() const override { return base_->Kind(); }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<TakeoverPilot>(*this); }
  StickCommand Command(const PilotView& view) override {
    return view.t + 1e-9 >= at_ ? then_.Command(view) : base_->Command(view);
  }

 private:
  std::unique_ptr<Pilot> base_;
  double at_;
  TimelinePilot then_;
};

// ---------------------------------------------------------------- waypoints

/// Flies at each waypoint in turn at a fixed speed, blind to obstacles, heading unchanged.
class WaypointsPilot final : public Pilot {
 public:
  WaypointsPilot(std::vector<Eigen::Vector3d> wps, double speed, double tol)
      : wps_(std::move(wps)), speed_(speed), tol_(tol) {}
  std::string Kind() const override { return "waypoints"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<WaypointsPilot>(*this); }
  StickCommand Command(const PilotView& view) override {
    while (next_ < wps_.size() && (wps_[next_] - view.body.p_W).norm() < tol_) ++next_;
    if (next_ >= wps_.size()) return StickCommand();
    const Eigen::Vector3d d = wps_[next_] - view.body.p_W;
    // Slow into the last waypoint; fly through the others at speed.
    double v = speed_;
    if (next_ + 1 == wps_.size()) v = std::min(speed_, 1.2 * d.norm());
    const Eigen::Vector3d v_W = d.normalized() * v;
    const double c = std::cos(view.yaw), s = std::sin(view.yaw);
    StickCommand cmd;
    cmd.forward = c * v_W.x() + s * v_W.y();
    cmd.left = -s * v_W.x() + c * v_W.y();
    cmd.up = v_W.z();
    return cmd;
  }

 private:
  std::vector<Eigen::Vector3d> wps_;
  double speed_, tol_;
  size_t next_ = 0;
};

std::unique_ptr<Pilot> LoadWaypoints(const YamlReader& r) {
  r.RequireKeys({"type", "speed", "tolerance", "waypoints", "description", "takeover"});
  const double speed = r.PositiveNumber("speed");
  const double tol = r.Has("tolerance") ? r.PositiveNumber("tolerance") : 0.5;
  const YamlReader list = r.Child("waypoints");
  std::vector<Eigen::Vector3d> wps;
  for (size_t i = 0; i < list.Size(); ++i) {
    const Eigen::VectorXd v = list.At(i).AsVector(3);
    wps.emplace_back(v[0], v[1], v[2]);
  }
  if (wps.empty()) r.Fail("waypoints", "expected at least one waypoint");
  return std::make_unique<WaypointsPilot>(std::move(wps), speed, tol);
}

// ---------------------------------------------------------------- operator

/// A human-like operator: flies fast at the goal (through the world's `route` hints when it
/// has them), notices obstacles only within its lookahead, dodges them with a margin it
/// underestimates, reacts after a delay, and its sticks are noisy. When the safety module
/// takes over it lets go of the sticks, yaws in place towards free space, and flies on
/// at its normal speed, as the paper's operators did (a caution slow-down is optional).
/// `trained`: the same model, flown as the trainee guidance teaches while held (GuidedHold);
/// with no hold it flies exactly as the operator does for the same seed.
class OperatorPilot final : public Pilot {
 public:
  OperatorPilot(const OperatorParams& p, uint64_t seed, const VehicleParams& v, bool trained = false)
      : p_(p), vehicle_(v), rng_(MixSeed(seed, 0x09E7A70Full)), trained_(trained) {
    lookahead_ = std::max(p.lookahead_min, p.lookahead + rng_.Uniform(-1, 1) * p.lookahead_spread);
    margin_ = p.margin + rng_.Uniform(-1, 1) * p.margin_spread;
    speed_factor_ = rng_.Uniform(p.speed_factor_min, p.speed_factor_max);
  }
  std::string Kind() const override { return trained_ ? "trained" : "operator"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<OperatorPilot>(*this); }

  StickCommand Command(const PilotView& view) override {
    // The operator thinks every think_period; its sticks reach the vehicle reaction_time later.
    if (view.t + 1e-9 >= next_think_) {
      next_think_ = view.t + p_.think_period;
      delay_.push_back({view.t + p_.reaction_time, Think(view)});
    }
    while (delay_.size() > 1 && delay_[1].first <= view.t + 1e-9) delay_.pop_front();
    if (!delay_.empty() && delay_.front().first <= view.t + 1e-9) current_ = delay_.front().second;
    return current_;
  }

 private:
  Eigen::Vector3d Target(const PilotView& v) {
    const World& w = *v.world;
    const std::vector<Eigen::Vector3d>& route = w.route;
    while (route_i_ < route.size()) {  // next route point once within route_reach of this one
      const Eigen::Vector3d d = route[route_i_] - v.body.p_W;
      if (d.head<2>().norm() > p_.route_reach) break;
      ++route_i_;
    }
    return route_i_ < route.size() ? route[route_i_] : w.goal_W;
  }

  /// Clearance from surfaces along a horizontal probe line from p in direction `dir`.
  double FirstBlocked(const PilotView& v, const Eigen::Vector3d& dir, double need) const {
    for (double s = p_.dodge_probe_start; s <= lookahead_; s += p_.dodge_probe_step) {
      const Eigen::Vector3d q = v.body.p_W + s * dir;
      if (v.index->NearestDistance(q) < need) return s;
    }
    return -1;
  }

  void UpdateNoise(double dt) {
    const double a = std::exp(-dt / p_.noise_time);
    const double b = p_.stick_noise * std::sqrt(1 - a * a);
    for (double& n : noise_) n = a * n + b * rng_.Normal();
  }

  StickCommand Think(const PilotView& v) {
    // Long (110 lines) because: one decision of the calibrated operator in its order (noise, climb,
    // recovery yaw, dodge, speed, goal, the trained pilot's way on after a hand-back); each stage's
    // constants are named in OperatorParams and unit-tested.
    UpdateNoise(p_.think_period);
    const TeleopParams& tp = vehicle_.teleop;
    const double need = vehicle_.Radius() + margin_;
    const Eigen::Vector3d target = Target(v);
    StickCommand c;
    c.up = std::clamp(p_.climb_gain * (target.z() - v.body.p_W.z()), -tp.vertical_speed, tp.vertical_speed);

    if (v.safety_state != safety::SupervisorState::kMonitoring) {
      // Taken over: let go of the sticks while stopping, then yaw in place to free space.
      was_stopped_ = true;
      caution_until_ = v.t + p_.caution_time;
      c.up = 0;
      if (trained_) return GuidedHold(v, target, c);
      if (v.safety_state == safety::SupervisorState::kStopping) {
        have_escape_heading_ = false;
        return c;
      }
      if (!have_escape_heading_) {
        escape_heading_ = ChooseFreeHeading(v, target, need, 0);
        have_escape_heading_ = true;
        escape_tries_ = 0;
        aligned_since_ = -1;
      }
      const double err = WrapAngle(escape_heading_ - v.yaw);
      c.yaw_rate = std::clamp(p_.yaw_gain * p_.recovery_yaw_boost * err, -tp.yaw_rate, tp.yaw_rate);
      if (std::fabs(err) < p_.recovery_align) {
        c.forward = p_.recovery_speed_fraction * p_.speed;
        if (aligned_since_ < 0) aligned_since_ = v.t;
        // The vehicle does not respond: the safety module holds it. Let go, look elsewhere.
        if (v.t - aligned_since_ > p_.recovery_give_up) {
          escape_heading_ = ChooseFreeHeading(v, target, need, ++escape_tries_);
          aligned_since_ = -1;
          c.forward = 0;
        }
      }
      return c;
    }
    if (have_escape_heading_) {
      // Just handed back: hold the escape heading for a while, to get past the obstacle.
      commit_until_ = v.t + p_.commit_time;
      have_escape_heading_ = false;
    }

    const Eigen::Vector3d to_target = target - v.body.p_W;
    double heading = v.t < commit_until_ ? escape_heading_ : std::atan2(to_target.y(), to_target.x());
    const Eigen::Vector3d fwd(std::cos(v.yaw), std::sin(v.yaw), 0.0);
    const Eigen::Vector3d left_dir(-fwd.y(), fwd.x(), 0.0);
    Eigen::Vector3d motion = v.body.v_W;
    motion.z() = 0;
    motion = motion.norm() > p_.moving_speed ? Eigen::Vector3d(motion.normalized()) : fwd;
    // Dodge: the first blocked point along the motion, if it is within the lookahead.
    const double s = FirstBlocked(v, motion, need);
    if (s > 0) {
      const Eigen::Vector3d ahead = v.body.p_W + s * motion;
      const Eigen::Vector3d side(-motion.y(), motion.x(), 0.0);
      const double cl = v.index->NearestDistance(ahead + p_.dodge_probe_near * side) +
                        v.index->NearestDistance(ahead + p_.dodge_probe_far * side);
      const double cr = v.index->NearestDistance(ahead - p_.dodge_probe_near * side) +
                        v.index->NearestDistance(ahead - p_.dodge_probe_far * side);
      if (dodge_side_ == 0) dodge_side_ = cl >= cr ? 1 : -1;
      const double urgency = 1.0 - s / lookahead_;
      // Lateral stick towards the freer side, eased off if that side is close already.
      const double side_room = v.index->NearestDistance(v.body.p_W + p_.dodge_side_probe * dodge_side_ * side);
      const double room = std::clamp((side_room - need) / p_.dodge_room_scale, 0.0, 1.0);
      c.left = p_.dodge_gain * urgency * room * left_dir.dot(dodge_side_ * side);
      heading += dodge_side_ * p_.dodge_heading_bias * urgency;
    } else {
      dodge_side_ = 0;
    }
    const double err = WrapAngle(heading - v.yaw);
    c.yaw_rate = std::clamp(p_.yaw_gain * err, -tp.yaw_rate, tp.yaw_rate);
    double speed = p_.speed * speed_factor_;
    if (v.t < caution_until_) speed *= p_.caution_after_stop;
    // Humans ease off for sharp turns and near the goal.
    speed *= std::max(p_.turn_speed_floor, std::cos(std::min(std::fabs(err), M_PI / 2)));
    const double to_goal = (v.world->goal_W - v.body.p_W).norm();
    speed = std::min(speed, p_.goal_approach_speed + p_.goal_approach_gain * to_goal);  // slow into the goal to hit it
    // A turn coming up at the next route point: ease off as a person would, late.
    if (route_i_ + 1 <= v.world->route.size()) {
      const std::vector<Eigen::Vector3d>& route = v.world->route;
      const Eigen::Vector3d next = route_i_ + 1 < route.size() ? route[route_i_ + 1] : v.world->goal_W;
      const Eigen::Vector3d a = (target - v.body.p_W), b = (next - target);
      const double dist = a.head<2>().norm();
      if (dist < p_.turn_anticipation && b.head<2>().norm() > 1e-6 && dist > 1e-6) {
        const double cosang = a.head<2>().normalized().dot(b.head<2>().normalized());
        const double turn = std::acos(std::clamp(cosang, -1.0, 1.0));
        speed = std::min(speed, std::max(p_.route_turn_min_speed, p_.speed * (1.0 - p_.route_turn_slowdown * turn / (M_PI / 2))));
      }
    }
    // Homing in on the goal: a person steadies the sticks and cancels sideways drift.
    const double focus = std::clamp(to_goal / p_.goal_focus_distance, 0.0, 1.0);
    if (focus < 1.0) {
      const Eigen::Vector3d los = (v.world->goal_W - v.body.p_W).normalized();
      const Eigen::Vector3d drift = v.body.v_W - v.body.v_W.dot(los) * los;
      c.left -= (1.0 - focus) * p_.goal_drift_gain * left_dir.dot(drift);
    }
    c.forward = speed + p_.noise_forward_scale * focus * noise_[0];
    c.left = std::clamp(c.left + focus * noise_[1], -tp.lateral_speed, tp.lateral_speed);
    c.yaw_rate = std::clamp(c.yaw_rate + p_.noise_yaw_scale * focus * noise_[2], -tp.yaw_rate, tp.yaw_rate);
    c.forward = std::clamp(c.forward, -tp.forward_speed, std::max(tp.forward_speed, p_.speed));
    if (trained_ && v.t < commit_until_) {
      // Just handed back: the trained pilot flies on the way it pushed (the accepted arrow),
      // whatever its heading, while it yaws round to it: the stick turned by the heading error.
      const double rel = WrapAngle(escape_heading_ - v.yaw), f = c.forward, l = c.left;
      c.forward = std::clamp(f * std::cos(rel) - l * std::sin(rel), -tp.forward_speed, tp.forward_speed);
      c.left = std::clamp(f * std::sin(rel) + l * std::cos(rel), -tp.lateral_speed, tp.lateral_speed);
    }
    return c;
  }

  /// Held, as the trainee guidance teaches: sticks centred while the banner says "release the
  /// sticks" (stopping, or held before the supervisor has seen them centred), then a push at
  /// recovery_speed_fraction of its speed along the accepted arrow nearest the way to its
  /// target, without yawing. An arrow still refused after recovery_give_up is passed over for
  /// the rest of this stop; with no arrow accepted it yaws in place to look around. `c` holds
  /// the climb stick already zeroed.
  StickCommand GuidedHold(const PilotView& v, const Eigen::Vector3d& target, StickCommand c) {
    const bool push = v.safety_state == safety::SupervisorState::kHolding &&
                      (v.safety_phase == safety::Phase::kNeutralHold || v.safety_phase == safety::Phase::kRefused);
    if (v.safety_state == safety::SupervisorState::kStopping) passed_over_ = 0;  // a new stop
    if (!push || !v.handback_sectors) {
      have_escape_heading_ = false;
      refused_since_ = -1.0;
      return c;
    }
    if (v.safety_phase != safety::Phase::kRefused || !have_escape_heading_) {
      refused_since_ = -1.0;
    } else if (refused_since_ < 0) {
      refused_since_ = v.t;
    } else if (v.t - refused_since_ > p_.recovery_give_up) {
      passed_over_ |= 1u << push_sector_;
      refused_since_ = -1.0;
    }
    const std::vector<int8_t> accepted = v.handback_sectors();
    const Eigen::Vector3d d = target - v.body.p_W;
    const double want = std::atan2(d.y(), d.x());
    int best = -1;
    double best_err = 0.0;
    for (int k = 0; k < static_cast<int>(accepted.size()); ++k) {
      if (!accepted[static_cast<size_t>(k)] || (passed_over_ >> k & 1u)) continue;
      const double err = std::fabs(WrapAngle(GuidanceSectorYaw(k) - want));
      if (best < 0 || err < best_err) best = k, best_err = err;
    }
    const TeleopParams& tp = vehicle_.teleop;
    if (best < 0) {
      // "No way is clear here: yaw to look around": towards the target's side.
      have_escape_heading_ = false;
      const double side = WrapAngle(want - v.yaw) >= 0 ? 1.0 : -1.0;
      c.yaw_rate = side * std::min(tp.yaw_rate, p_.yaw_gain * p_.recovery_yaw_boost * p_.recovery_turnaround_step);
      return c;
    }
    if (!have_escape_heading_ || push_sector_ != best) refused_since_ = -1.0;
    push_sector_ = best;
    escape_heading_ = GuidanceSectorYaw(best);
    have_escape_heading_ = true;  // on hand-back: commit_time flying this way
    const double rel = WrapAngle(escape_heading_ - v.yaw), s = p_.recovery_speed_fraction * p_.speed;
    c.forward = s * std::cos(rel);
    c.left = s * std::sin(rel);
    return c;
  }

  /// The heading nearest to the target direction whose line ahead looks clear to the operator.
  /// `skip` earlier choices are passed over (they did not work out).
  double ChooseFreeHeading(const PilotView& v, const Eigen::Vector3d& target, double need,
                           int skip) const {
    const Eigen::Vector3d d = target - v.body.p_W;
    const double base = std::atan2(d.y(), d.x());
    for (int k = 0; k <= p_.recovery_search_steps; ++k) {
      for (int sgn : {1, -1}) {
        const double h = base + sgn * k * p_.recovery_search_step * kDeg;
        const Eigen::Vector3d dir(std::cos(h), std::sin(h), 0.0);
        if (FirstBlocked(v, dir, need + p_.recovery_extra_clearance) < 0 && skip-- <= 0) return h;
        if (k == 0) break;
      }
    }
    return v.yaw + M_PI - skip * p_.recovery_turnaround_step;  // nothing looks clear: turn around
  }

  OperatorParams p_;
  VehicleParams vehicle_;
  Rng rng_;
  double lookahead_, margin_, speed_factor_;
  double next_think_ = 0.0;
  std::deque<std::pair<double, StickCommand>> delay_;
  StickCommand current_;
  double noise_[3] = {0, 0, 0};
  size_t route_i_ = 0;
  int dodge_side_ = 0;
  bool was_stopped_ = false;
  bool have_escape_heading_ = false;
  double escape_heading_ = 0.0;
  int escape_tries_ = 0;
  double commit_until_ = -1.0;
  double aligned_since_ = -1.0;
  double caution_until_ = -1.0;
  // The trained pilot's hold (GuidedHold).
  bool trained_ = false;
  int push_sector_ = 0;        ///< the arrow it pushes
  uint32_t passed_over_ = 0;   ///< arrows still refused after recovery_give_up, this stop
  double refused_since_ = -1.0;
};
static_assert(kGuidanceSectors <= 32, "passed_over_ is a 32-bit set of sectors");

std::unique_ptr<Pilot> LoadOperator(const YAML::Node& root, const std::string& file, uint64_t seed,
                                    const VehicleParams& v, const Overrides& overrides, bool trained) {
  // Every field from the parameter table (engine/param_table.cpp: ranges, units, meanings).
  return std::make_unique<OperatorPilot>(
      ReadOperatorParams(root, file, {"type", "description", "takeover"}, overrides), seed, v, trained);
}

}  // namespace

safety::VelocityCommand ToWorld(const StickCommand& c, double yaw) {
  safety::VelocityCommand v;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  v.v_W = Eigen::Vector3d(cy * c.forward - sy * c.left, sy * c.forward + cy * c.left, c.up);
  v.yaw_rate = c.yaw_rate;
  return v;
}

std::unique_ptr<Pilot> MakePilot(const std::string& name, uint64_t seed, const VehicleParams& v,
                                 const Overrides& overrides) {
  std::string file = name;
  if (name.find('/') == std::string::npos && name.find('.') == std::string::npos) {
    file = ResolveBuiltin(AssetPath("pilots"), name, "pilot");
  }
  const YAML::Node root = YamlReader::LoadFile(file);
  const YamlReader r(root, file);
  const std::string type = r.String("type");
  const bool model = type == "operator" || type == "trained";  // the operator model's parameters
  if (!model && !overrides.empty())
    throw InputError("--set " + overrides.front().Text() + ": the pilot " + file +
                     " is not the operator model (type " + type + "); operator.* needs --pilot operator or a type: operator file");
  std::unique_ptr<Pilot> pilot;
  if (type == "timeline") pilot = LoadTimeline(r);
  else if (type == "waypoints") pilot = LoadWaypoints(r);
  else if (model) pilot = LoadOperator(root, file, seed, v, overrides, type == "trained");
  else r.Fail("type", "expected timeline, waypoints, operator or trained, got '" + type + "'");
  if (!r.Has("takeover")) return pilot;
  const YamlReader t = r.Child("takeover");
  t.RequireKeys({"at", "commands"});
  const double at = t.Number("at");
  if (at < 0) t.Fail("at", "expected a time >= 0");
  return std::make_unique<TakeoverPilot>(std::move(pilot), at, TimelinePilot(ReadCommands(t.Child("commands"), at)));
}

}  // namespace skystop
