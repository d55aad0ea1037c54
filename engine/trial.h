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

/// What a trial accumulates from the true world: its summary, its trajectory log and the
/// running sums behind them.
struct TrialMetrics {
  TrialSummary summary;
  std::vector<TrajectoryRow> rows;
  double obstacle_distance = 0;  ///< true distance to the nearest obstacle now (m)
  double dist_sum = 0;           ///< of obstacle_distance over the steps, for the mean
  long dist_n = 0;
  double controlled_time = 0, controlled_distance = 0;  ///< while the pilot's command flew
  bool last_stop_fallback = false;
  safety::Phase last_phase = safety::Phase::kFree;
};

/// Everything in a trial that changes as it flies, beside the constant TrialConfig (as
/// MuJoCo splits mjData from mjModel): a plain value that copies whole. Trial::Save()
/// returns one, and Trial::Restore() puts one back, after which the trial flies on bit for
/// bit as it flew from the save: the same summary, the same trajectory.
struct TrialState {
  TrialState(ObservedMap m, safety::Supervisor s) : map(std::move(m)), supervisor(std::move(s)) {}

  double t = 0;  ///< s of sim time (step * dt)
  long step = 0;
  bool done = false;
  // The vehicle: the Bullet world (filled by Save(): while flying, Physics holds it), the
  // rotors, the controller, the true body state.
  PhysicsState physics;
  RotorState rotors;
  ControllerState ctrl;
  BodyState body;
  // The state estimate the safety module sees, and the differences behind it.
  safety::VehicleState vstate;
  Eigen::Vector3d prev_v = Eigen::Vector3d::Zero(), prev_a = Eigen::Vector3d::Zero();
  // The pilot and its latest command.
  PilotHolder pilot;
  StickCommand stick;                ///< heading frame
  safety::VelocityCommand pilot_cmd;  ///< world frame
  // Sensing: the sensor's random stream, the observed map, the next scan's time.
  Rng sensor_noise{0};
  ObservedMap map;
  double next_scan = 0;
  // The safety module, the method in force and one asked for (the game's toggle).
  safety::Supervisor supervisor;
  safety::VehicleState seen;          ///< the estimate the supervisor was given (faults in)
  safety::SupervisorOutput last_out;  ///< what the supervisor let through at the last step
  safety::Method method = safety::Method::kOn, pending_method = safety::Method::kOn;
  bool last_tracking = false;
  // Faults (engine/faults.h): their own random stream, so that a trial without faults
  // draws exactly what it drew before they existed.
  Rng fault_rng{0};
  std::deque<std::pair<double, Scan>> late_scans;  ///< map.latency: (due time, scan)
  Eigen::Vector3d wind_dir_W = Eigen::Vector3d::UnitX(), bias_W = Eigen::Vector3d::Zero();
  Eigen::Vector2d gust = Eigen::Vector2d::Zero();
  bool rotor_failed = false;
  TrialMetrics metrics;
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
  bool Done() const { return s_.done; }
  void RunToEnd();

  /// The state as it is now (a deep copy: map, supervisor, pilot and all).
  TrialState Save() const;
  /// The same into an earlier saved state, reusing its buffers (a ring of checkpoints
  /// allocates nothing after its first round).
  void SaveTo(TrialState* out) const;
  /// Goes back (or on) to a state Save() returned, from this trial or another built from the
  /// same config.
  void Restore(const TrialState& state);
  /// Hands the sticks to another pilot from the next Step() on (a falsifier branch's
  /// takeover). The summary's pilot stays the one the trial started with.
  void SetPilot(std::unique_ptr<Pilot> pilot);
  /// Moves the time limit (a falsifier branch flies a few seconds, as `--max-time` would
  /// have it: the flight before the limit does not depend on it).
  void SetMaxTime(double max_time);

  double t() const { return s_.t; }
  double dt() const { return dt_; }
  const TrialConfig& config() const { return config_; }
  const World& world() const { return config_.world; }
  const BodyState& body() const { return s_.body; }
  const RotorState& rotors() const { return s_.rotors; }
  const safety::VehicleState& vehicle_state() const { return s_.vstate; }
  const ObservedMap& map() const { return s_.map; }
  const safety::Supervisor& supervisor() const { return s_.supervisor; }
  const safety::VelocityCommand& pilot_command() const { return s_.pilot_cmd; }
  const TrialSummary& Summary() const { return s_.metrics.summary; }
  /// The summary of the flight so far: Summary() once Done(), else the figures as if the
  /// trial ended now with outcome "timeout" (the Python module's Trial.summary()).
  TrialSummary SummarySoFar() const;
  /// The estimate the supervisor was given at the last step (the state estimate with the
  /// state faults added) and what it let through to the controller.
  const safety::VehicleState& seen_state() const { return s_.seen; }
  const safety::SupervisorOutput& supervisor_output() const { return s_.last_out; }
  /// The stick command the pilot gave at the last Step() (heading frame).
  const StickCommand& last_stick() const { return s_.stick; }
  /// Asks for another safety method mid-flight (the game's toggle). It takes effect at the
  /// start of the first Step() at which the supervisor is monitoring (a stop in progress is
  /// flown to its end first) with a fresh supervisor, and is listed in the summary's
  /// safety_changes. A later request replaces a pending one.
  void RequestMethod(safety::Method m);
  /// The safety method in force now (config().method is the one the trial started with).
  safety::Method method() const { return s_.method; }
  /// True while a requested method waits for the current stop to end.
  bool method_pending() const { return s_.pending_method != s_.method; }
  /// Ends the trial now with the given outcome (a player quitting: "timeout").
  void Abort(const std::string& outcome) { if (!s_.done) Finish(outcome); }
  /// Rows logged so far (one every 0.02 s of sim time, and the last state).
  const std::vector<TrajectoryRow>& Trajectory() const { return s_.metrics.rows; }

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
  safety::Supervisor MakeSupervisor(safety::Method m) const;

  // The model: constant for the trial.
  TrialConfig config_;
  std::function<long()> clock_us_;
  double dt_;
  int log_every_ = 1;
  WorldIndex index_;
  Physics physics_;     ///< the live Bullet world (its state goes in and out of s_.physics)
  RangeSensor sensor_;  ///< the ray pattern (its random stream is s_.sensor_noise)
  Scan scan_;           ///< scratch
  // The data: everything that changes.
  TrialState s_;
};

/// Writes the summary as one JSON object (deterministic byte for byte for the same inputs,
/// except stops[*].plan_time_us).
std::string SummaryJson(const TrialSummary& s, int indent = -1);
/// trajectory.csv's header row (no newline); engine/columns.h gives each column's unit.
std::string TrajectoryCsvHeader();
/// Writes trajectory.csv (header row first).
void WriteTrajectoryCsv(const std::vector<TrajectoryRow>& rows, std::ostream& out);

}  // namespace skystop
