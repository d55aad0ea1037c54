#pragma once
// One headless trial (interfaces.md section 1, `skystop run`): a pilot flies the quadrotor
// through an arena with the safety supervisor on the seam between them and the controller.
// Ends on reaching the goal, first contact with anything, leaving the bounds, or the time
// limit. Everything runs on simulation time; the only wall-clock figure (plan_time_us) comes
// from a clock the caller injects.

#include "engine/controller.h"
#include "engine/faults.h"
#include "engine/observed_map.h"
#include "engine/physics.h"
#include "engine/pilots.h"
#include "engine/sensor.h"
#include "engine/vehicle.h"
#include "engine/world.h"
#include "safety/params.h"
#include "safety/supervisor.h"

#include <cstdint>
#include <deque>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace skystop {

/// Parses "off" | "on" | "brake" | "limiter"; false when unknown.
bool ParseMethod(const std::string& s, safety::Method* m);
const char* MethodName(safety::Method m);
/// Every safety mode, in order (the CLI's `all`, the game's toggle).
const std::vector<safety::Method>& AllMethods();
/// The mode `dir` steps after `m` in AllMethods(), wrapping around.
safety::Method NextMethod(safety::Method m, int dir);

/// Everything a trial needs; constant for its duration.
struct TrialConfig {
  World world;
  std::string pilot;  ///< built-in name or pilot file
  safety::Method method = safety::Method::kOn;
  safety::SafetyParams safety;
  VehicleParams vehicle;
  SensorParams sensor;
  uint64_t seed = 0;
  double max_time = 0;  ///< s; 0 means the world's max_time
  bool sensing = true;  ///< false: no sensor, empty map (physics-and-control benchmarks)
  Overrides overrides;  ///< the `--set` and `--fault` in force (recorded in the summary)
  Faults faults;        ///< from the fault.* overrides (engine/faults.h); all off by default
};

/// Loads the default asset files (vehicle, sensor, safety) and the world; throws InputError.
/// `overrides` (from ParseOverrides) are applied over the asset files; operator.* ones reach
/// the pilot when the Trial builds it.
TrialConfig MakeTrialConfig(const std::string& world, const std::string& pilot,
                            safety::Method method, uint64_t seed, double max_time,
                            const Overrides& overrides = {});

/// The first contact, as the summary reports it.
struct CollisionInfo {
  double t = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  std::string object;
};

/// Where one stop's time went (extension; seconds of sim time, from the supervisor's
/// Phase at each control step): the stop trajectory, then the hold split into the time before
/// the pilot centred the sticks, with sticks centred (the operator's recovery yaw) and with
/// a command the hand-back rule refused.
struct StopCost {
  double stop_s = 0;           ///< flying the stop trajectory
  double await_neutral_s = 0;  ///< held, sticks not yet centred since the stop
  double recovery_s = 0;       ///< held, sticks centred
  double refused_s = 0;        ///< held, a command refused
  int refusals = 0;            ///< refused episodes (a run of refused steps counts once)
  double handback_t = safety::kNaN;  ///< sim time control was returned (NaN: never)
  bool restop = false;         ///< issued within 2 s of the previous stop's hand-back
  double since_handback_s = safety::kNaN;  ///< from the previous stop's hand-back (NaN: none)
  double HeldS() const { return await_neutral_s + recovery_s + refused_s; }
  double TotalS() const { return stop_s + HeldS(); }
};

/// A stop as the summary reports it (contract fields plus where it happened).
struct StopEvent {
  safety::StopRecord record;
  long plan_time_us = 0;
  StopCost cost;
};

/// The trial summary (interfaces.md section 4).
struct TrialSummary {
  std::string world, pilot, safety;
  uint64_t seed = 0;
  std::string outcome = "timeout";  ///< success | collision | timeout | out_of_bounds
  bool collided = false;
  CollisionInfo collision;
  double time_s = 0, distance_flown_m = 0, mean_speed_mps = 0, max_speed_mps = 0;
  double mean_obstacle_distance_m = 0, min_obstacle_distance_m = 0;
  bool has_obstacles = false;
  std::vector<StopEvent> stops;
  /// How a trial failed, for the experiment report: "" when it did not, else "collision"
  /// (safety off or limiter), "collision while stopping", "collision during a fallback stop",
  /// "collision in free flight", "timeout in flight", "timeout while held by the safety module".
  std::string failure_mode;
  /// Mid-flight changes of the safety method (the game's toggle), as (sim time, method), in
  /// order; `safety` is the method the trial started with. Extension: in the JSON only when
  /// not empty.
  std::vector<std::pair<double, std::string>> safety_changes;
  /// Where the speed goes (extensions): time the controller flew the supervisor's stop or
  /// hold instead of the pilot's command, and the mean speed over the rest of the trial.
  double intervention_time_s = 0, controlled_mean_speed_mps = 0;
  /// The `--set` overrides and `--fault`s in force, in the order given (summary keys
  /// `overrides`, an object of "SECTION.KEY": value, and `faults`, of "NAME": value;
  /// interfaces.md section 6).
  Overrides overrides;
};

/// One row of trajectory.csv.
struct TrajectoryRow {
  double t;
  Eigen::Vector3d p, v;
  double yaw;
  safety::SupervisorState state;
  double c_stop_min, c_stop_distance, c_stop_angle, obstacle_distance;
  double c_stop_point_z;  ///< height of the point with the least C_stop (floor points sit near 0)
  safety::VelocityCommand cmd;
};

/// A running trial. Construct, Step() until Done(), then Summary().
class Trial {
 public:
  /// `clock_us` (may be empty) returns wall-clock microseconds; used for plan_time_us only.
  explicit Trial(const TrialConfig& config, std::function<long()> clock_us = {});
  /// Same, with a pilot supplied by the caller (a live gamepad, a replay); config.pilot is
  /// then only a label.
  Trial(const TrialConfig& config, std::unique_ptr<Pilot> pilot, std::function<long()> clock_us = {});
  ~Trial();

  void Step();
  bool Done() const { return done_; }
  void RunToEnd();

  double t() const { return t_; }
  double dt() const { return dt_; }
  const TrialConfig& config() const { return config_; }
  const World& world() const { return config_.world; }
  const BodyState& body() const { return body_; }
  const RotorState& rotors() const { return rotors_; }
  const safety::VehicleState& vehicle_state() const { return vstate_; }
  const ObservedMap& map() const { return *map_; }
  const safety::Supervisor& supervisor() const { return *supervisor_; }
  const safety::VelocityCommand& pilot_command() const { return pilot_cmd_; }
  const TrialSummary& Summary() const { return summary_; }
  /// The stick command the pilot gave at the last Step() (heading frame).
  const StickCommand& last_stick() const { return stick_; }
  /// Asks for another safety method mid-flight (the game's toggle). It takes effect at the
  /// start of the first Step() at which the supervisor is monitoring (a stop in progress is
  /// flown to its end first) with a fresh supervisor, and is listed in the summary's
  /// safety_changes. A later request replaces a pending one.
  void RequestMethod(safety::Method m);
  /// The safety method in force now (config().method is the one the trial started with).
  safety::Method method() const { return method_; }
  /// True while a requested method waits for the current stop to end.
  bool method_pending() const { return pending_method_ != method_; }
  /// Ends the trial now with the given outcome (a player quitting: "timeout").
  void Abort(const std::string& outcome) { if (!done_) Finish(outcome); }
  /// Rows logged so far (one every 0.02 s of sim time, and the last state).
  const std::vector<TrajectoryRow>& Trajectory() const { return rows_; }

 private:
  // One Step(), in order: the named stages of a fixed time step.
  void ApplyPendingMethod();  ///< a safety mode switched mid-flight, once monitoring
  void Sense();               ///< a scan into the map at the sensor's rate
  void ApplyFaults();         ///< rotor failure, wind
  void AskPilot();            ///< the pilot's stick command, in the world frame
  safety::SupervisorOutput Supervise();  ///< the safety module's verdict and its stop records
  void Actuate(const safety::SupervisorOutput& out);  ///< controller, rotors, one physics step
  void Estimate();            ///< the state estimate from the new body state
  void Measure(bool tracked, const Eigen::Vector3d& p_prev);  ///< metrics from the true world
  void Judge();               ///< collision, bounds, goal, timeout
  void Finish(const std::string& outcome);
  void Log();
  void AccountStop(bool stop_issued);

  TrialConfig config_;
  std::function<long()> clock_us_;
  double dt_, t_ = 0;
  long step_ = 0;
  int log_every_ = 1;
  bool done_ = false;
  WorldIndex index_;
  Physics physics_;
  RotorState rotors_;
  ControllerState ctrl_;
  BodyState body_;
  safety::VehicleState vstate_;
  Eigen::Vector3d prev_v_ = Eigen::Vector3d::Zero(), prev_a_ = Eigen::Vector3d::Zero();
  std::unique_ptr<Pilot> pilot_;
  RangeSensor sensor_;
  Scan scan_;
  std::unique_ptr<ObservedMap> map_;
  double next_scan_ = 0;
  std::unique_ptr<safety::Supervisor> supervisor_;
  safety::VelocityCommand pilot_cmd_;
  StickCommand stick_;
  bool last_tracking_ = false;
  double obstacle_distance_ = 0;
  double dist_sum_ = 0;
  long dist_n_ = 0;
  TrialSummary summary_;
  std::vector<TrajectoryRow> rows_;
  bool last_stop_fallback_ = false;
  safety::Phase last_phase_ = safety::Phase::kFree;
  double controlled_time_ = 0, controlled_distance_ = 0;
  safety::Method method_ = safety::Method::kOn, pending_method_ = safety::Method::kOn;
  // Faults (engine/faults.h): their own random stream, so that a trial without faults draws
  // exactly what it drew before they existed.
  Rng fault_rng_;
  std::deque<std::pair<double, Scan>> late_scans_;  ///< map.latency: (due time, scan)
  Eigen::Vector3d wind_dir_W_ = Eigen::Vector3d::UnitX(), bias_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d gust_ = Eigen::Vector2d::Zero();
  bool rotor_failed_ = false;
};

/// Writes the summary as one JSON object (deterministic byte for byte for the same inputs,
/// except stops[*].plan_time_us).
std::string SummaryJson(const TrialSummary& s, int indent = -1);
/// trajectory.csv's header row (no newline); engine/columns.h gives each column's unit.
std::string TrajectoryCsvHeader();
/// Writes trajectory.csv (header row first).
void WriteTrajectoryCsv(const std::vector<TrajectoryRow>& rows, std::ostream& out);

}  // namespace skystop
