#pragma once
// The supervisor sits on the seam between the pilot and the controller. Every control step
// it takes the vehicle state, the pilot's command and the observed map, and says what the
// controller flies: the pilot's command (possibly limited) or a stop trajectory to track.
//
// INTEGRATION CONTRACT (the engine relies on exactly this; extend, do not rename).

#include "safety/map_query.h"
#include "safety/params.h"
#include "safety/types.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace skystop::safety {

struct PlanProfile;  // stop_planner.h

/// Which safety method runs: none, the paper's method, or a baseline.
enum class Method { kOff, kOn, kBrake, kLimiter };

/// The supervisor's state machine.
enum class SupervisorState { kMonitoring, kStopping, kHolding };

/// "monitoring" | "stopping" | "holding" (the trajectory.csv `safety_state` column).
const char* ToString(SupervisorState s);

/// What the latest Step() did, finer than SupervisorState: where a stop's time goes (the
/// per-stop cost accounting of the experiment report).
enum class Phase {
  kFree,          ///< monitoring; the pilot flies
  kStopping,      ///< flying the stop trajectory
  kAwaitNeutral,  ///< held; the pilot has not centred the translational sticks since the stop
  kNeutralHold,   ///< held; sticks centred (the operator looks around, yaws in place)
  kRefused,       ///< held; the pilot commands motion the hand-back rule refuses
  kHandBack,      ///< held until this step, control returned at it
};
const char* ToString(Phase p);

/// One issued stop, with the contract's fields (plan_time_us is filled by the caller, who
/// owns the clock).
struct StopRecord {
  double t = kNaN;
  double speed_mps = kNaN;
  double obstacle_distance_m = kNaN;  ///< |r| to the observed point that triggered
  double angle_deg = kNaN;            ///< angle between velocity and r for that point
  double c_stop = kNaN;               ///< its C_stop
  std::string kind;                   ///< "escape" | "fallback"
  /// Which rule fired: "c_stop" (C_stop < beta), else "always_stop" (a point on the path
  /// within always_stop_distance), else "path" (the swept-path trigger).
  std::string trigger;
  int candidates_tried = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Constant(kNaN);        ///< vehicle position
  Eigen::Vector3d trigger_W = Eigen::Vector3d::Constant(kNaN);  ///< triggering point
};

/// What the controller should do this step.
struct SupervisorOutput {
  bool track = false;           ///< true: fly `reference` in tracking mode
  VelocityCommand velocity;     ///< when !track: the (possibly limited) pilot command
  TrackingReference reference;  ///< when track: the stop trajectory (or hold) reference
  bool stop_issued = false;     ///< a new stop began this step (see LastStop())
};

/// Diagnostics of the most recent monitor evaluation and stop plan, for drawing and plots.
struct Diagnostics {
  double c_stop_min = kNaN;                  ///< min C_stop this step (NaN: nothing ahead)
  double c_stop_distance = kNaN;             ///< |r| of the point with c_stop_min (m)
  double c_stop_angle = kNaN;                ///< its angle to the velocity (rad)
  Eigen::Vector3d c_stop_point_W = Eigen::Vector3d::Constant(kNaN);  ///< that point
  std::vector<Eigen::Vector3d> queried_W;    ///< observed points the monitor evaluated
  // Last plan (cleared when a new plan starts):
  std::vector<Eigen::Vector3d> grid_W;       ///< escape grid points kept after filtering
  std::vector<double> grid_cost;             ///< C_escape of each grid point
  std::vector<Eigen::Vector3d> sampled_W;    ///< stratified candidates, in cost order
  std::vector<int> sampled_verdict;          ///< 0 untried, 1 accepted, 2 infeasible, 3 collides
  std::vector<Eigen::Vector3d> stop_path_W;  ///< the executed stop trajectory, sampled
};

/// What the hand-back rule says of one command while held (see the rule below), with the
/// reason when it refuses: for the trainee's guidance and the logs.
enum class Refusal {
  kNone,        ///< accepted: control would be returned
  kNotNeutral,  ///< the sticks have not been centred since the stop trajectory ended
  kCStop,       ///< C_stop < beta for an observed point, judged from the hold point
  kAlwaysStop,  ///< an observed point ahead inside always_stop_distance
  kPath,        ///< the swept hull along the command clips an observed point
  kAhead,       ///< the monitor would fire again within handback_horizon of the command
};
const char* ToString(Refusal r);

struct HandBackVerdict {
  bool accept = false;
  Refusal reason = Refusal::kNone;
  double c_stop = kNaN;    ///< of the point that refused it (NaN for kNotNeutral, kNone)
  double distance = kNaN;  ///< |r| from the hold point to that point (m)
  Eigen::Vector3d point_W = Eigen::Vector3d::Constant(kNaN);
};

/// Runs the chosen method, one control step at a time. Deterministic; no clock, no I/O.
/// The rules it keeps (docs/design.md, "How a stop is decided"):
///  * kOn: Monitoring -> (the monitor fires) a stop is planned: Stopping, the pilot ignored
///    -> (the trajectory ends) Holding its end point at rest, the pilot's yaw rate passed
///    through -> (hand-back) Monitoring. No replanning during a stop.
///  * Hand-back: translation returns to the pilot only once the sticks have been centred
///    (|v_cmd| < neutral_threshold) since the stop ended, and then for a command that would
///    not fire the monitor from the hold point: C_stop, always-stop and the swept path over
///    its stopping distance plus handback_horizon of the command, and the monitor again every
///    0.1 s along that horizon (JudgeHandBack). A pilot pushing into an obstacle is held.
///  * Speed envelope (kOn, kBrake): the commanded speed is capped at EnvelopeSpeed().
///  * kBrake: kOn's trigger, states and hand-back; the stop is a straight brake at a_max with
///    no map check, recorded as kind "fallback" (the contract's only other kind).
///  * kLimiter: never stops; the pilot's velocity is limited (limiter.h). kOff: the pilot's
///    command unchanged. Every method runs the monitor each step (diagnostics().c_stop_min).
class Supervisor {
 public:
  Supervisor(Method method, const SafetyParams& params);
  ~Supervisor();
  /// A deep copy: the copy goes on from where this one is, step for step the same (a
  /// trial's saved state holds one). No map is held between steps.
  Supervisor(const Supervisor& other);
  Supervisor& operator=(const Supervisor& other);
  Supervisor(Supervisor&& other) noexcept;
  Supervisor& operator=(Supervisor&& other) noexcept;

  /// One control step at sim time t against the map as it is now. The monitor runs at every
  /// step, not only on the steps a scan arrives (the paper runs it at the map-update rate:
  /// between scans the vehicle moves, and the verdict with it). Returns what the controller
  /// flies.
  SupervisorOutput Step(double t, const VehicleState& state, const VelocityCommand& pilot,
                        const MapQuery& map);

  /// Escape points and stop trajectories must stay inside [lo_W, hi_W] shrunk by
  /// vehicle_radius + collision_margin (default: unbounded). Call before the first Step().
  void SetBounds(const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W);

  /// Times the phases of every stop plan into *profile (benchmarks; nullptr: none). Copies
  /// of this supervisor write to the same profile.
  void SetPlanProfile(PlanProfile* profile);

  SupervisorState state() const;
  Phase phase() const;                     ///< of the latest Step()
  int stops_issued() const;                ///< stops issued so far
  const StopRecord& LastStop() const;      ///< valid after a Step() with stop_issued
  const Diagnostics& diagnostics() const;  ///< of the latest Step()
  Method method() const;

  /// The hand-back rule's verdict on a translational command v_cmd_W (the pilot's, before
  /// the speed envelope) at the current hold, as Step() would judge it now with the sticks
  /// centred since the stop; changes nothing (the trial flies the same whether or not it is
  /// asked). Not holding: {accept: true}.
  HandBackVerdict JudgeHandBack(const Eigen::Vector3d& v_cmd_W, const MapQuery& map) const;
  /// The verdict on the pilot's command in the latest Step() (held steps only; kNotNeutral
  /// while the sticks wait to be centred, kNone at the hand-back).
  const HandBackVerdict& LastHandBack() const;
  /// Sim time the current (or last) hold began, and the last hand-back (NaN: none yet).
  double hold_start_t() const;
  double handback_t() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop::safety
