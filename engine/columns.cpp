#include "engine/columns.h"

#include "engine/param_table.h"

namespace skystop {
namespace {

struct Column {
  const char* name;
  const char* unit;
  const char* meaning;
};

// Names mean the same in every file they appear in (t is sim time wherever it is).
const Column kColumns[] = {
    // Labels of a trial (trials.csv, stops.csv, cases.csv).
    {"world", "", "the world's name"},
    {"pilot", "", "the pilot's name (a built-in or a file's stem)"},
    {"safety", "", "the safety mode: off, on (the paper's method), brake, limiter"},
    {"seed", "1", "the trial's seed (arena and sensor draws)"},
    {"outcome", "", "success, collision, timeout or out_of_bounds"},
    {"collided", "", "true when the vehicle touched an obstacle (the true world's)"},
    {"failure_mode", "", "how the trial failed (\"\" when it did not): the phase the collision or timeout came in"},
    {"collision_object", "", "the name of the obstacle hit (\"\" when none)"},
    // Trial totals (trials.csv).
    {"time_s", "s", "sim time the trial lasted"},
    {"mean_speed_mps", "m/s", "mean speed over the trial"},
    {"max_speed_mps", "m/s", "highest speed in the trial"},
    {"mean_obstacle_distance_m", "m", "mean distance to the nearest true obstacle surface"},
    {"min_obstacle_distance_m", "m", "least distance to the nearest true obstacle surface"},
    {"stops_issued", "1", "stops the safety module issued"},
    {"fallback_stops", "1", "of them, straight-brake fallbacks (no escape point was found)"},
    {"distance_flown_m", "m", "path length flown"},
    {"intervention_time_s", "s", "time the controller flew the safety module's stop or hold, not the pilot"},
    {"controlled_mean_speed_mps", "m/s", "mean speed over the time the pilot had control"},
    // One stop (stops.csv).
    {"t", "s", "sim time (of the row; in stops.csv, of the stop's start)"},
    {"speed_mps", "m/s", "speed when the stop was issued"},
    {"obstacle_distance_m", "m", "|r|: distance to the observed point that triggered the stop"},
    {"angle_deg", "deg", "angle between the velocity and r for that point"},
    {"c_stop", "1", "C_stop of that point (the paper's score: w1 |r| - w2 |v| + w3 acos(proj))"},
    {"kind", "", "escape (a stop to a searched escape point) or fallback (straight brake)"},
    {"plan_time_us", "us", "wall time the stop plan took (varies run to run; everything else is deterministic)"},
    {"candidates_tried", "1", "escape point candidates tried before one passed"},
    {"stop_s", "s", "time flying the stop trajectory"},
    {"await_neutral_s", "s", "time held after the stop before the pilot centred the sticks"},
    {"recovery_s", "s", "time held with centred sticks (the operator's recovery yaw)"},
    {"refused_s", "s", "time held while the pilot commanded motion the hand-back rule refused"},
    {"refusals", "1", "hand-backs refused"},
    {"held_s", "s", "await_neutral_s + recovery_s + refused_s"},
    {"handed_back", "", "true when control was handed back before the trial ended"},
    {"restop", "", "true when the stop came within 2 s of a hand-back"},
    {"trigger", "", "the rule that fired: c_stop (C_stop < beta), always_stop or path (swept path)"},
    {"since_handback_s", "s", "time since the previous hand-back (empty when none)"},
    // Positions and motion (trajectory.csv, the tracks, stops.csv).
    {"x", "m", "position, world frame x"},
    {"y", "m", "position, world frame y"},
    {"z", "m", "position, world frame z (up)"},
    {"vx", "m/s", "velocity, world frame x"},
    {"vy", "m/s", "velocity, world frame y"},
    {"vz", "m/s", "velocity, world frame z"},
    {"yaw", "rad", "heading about z"},
    {"speed", "m/s", "|v|"},
    {"safety_state", "", "the safety module's state: free, stopping, holding, ..."},
    {"c_stop_min", "1", "least C_stop over the observed points this step (empty: none ahead)"},
    {"obstacle_distance", "m", "distance to the nearest true obstacle surface"},
    {"cmd_vx", "m/s", "the commanded velocity, world frame x"},
    {"cmd_vy", "m/s", "the commanded velocity, world frame y"},
    {"cmd_vz", "m/s", "the commanded velocity, world frame z"},
    {"cmd_yaw_rate", "rad/s", "the commanded yaw rate"},
    {"c_stop_point_distance", "m", "|r| of the point with the least C_stop"},
    {"c_stop_point_angle_deg", "deg", "its angle to the velocity"},
    {"c_stop_point_z", "m", "its height (floor points sit near 0: the report plots them apart)"},
    {"trigger_x", "m", "the observed point that triggered the stop, world frame x"},
    {"trigger_y", "m", "that point, world frame y"},
    {"trigger_z", "m", "that point, world frame z (up; floor points sit near 0)"},
    // A falsification case (cases.csv).
    {"case", "", "the case's id: family-island-index"},
    {"family", "", "the scenario family"},
    {"mode", "", "the safety mode the case was flown under"},
    {"min_clearance_m", "m", "least distance between the vehicle's hull and an obstacle (ground excluded)"},
    {"observable", "", "true when the obstacle could have been seen in time (the rules of the falsifier)"},
    {"excluded_reason", "", "why a collision does not count against the safety module (\"\" when it does)"},
    {"parent", "", "the case this one was mutated from (\"\" for a first draw)"},
    {"round", "1", "the search round"},
    {"start_clearance_m", "m", "clearance at the start"},
    {"min_ground_clearance_m", "m", "least height above the ground"},
    {"score", "1", "robustness score (lower is worse; below 0 a collision)"},
    {"max_time_s", "s", "the case's time limit"},
    {"collision_t", "s", "sim time of the collision (empty when none)"},
    {"contact_speed_mps", "m/s", "speed at contact (empty when none)"},
    {"seen_cells", "1", "occupied map cells on the obstacle hit, seen before contact"},
    {"params", "", "the family's drawn parameters, name=value separated by ';'"},
    {"branch", "", "a branch from a near-miss state (falsify --branches): its takeover time, push speed (m/s) and angle (deg); empty for a case"},
    // A training session (inputs.csv, state.csv).
    {"step", "1", "control step (dt apart)"},
    {"forward", "m/s", "commanded forward velocity, body frame"},
    {"left", "m/s", "commanded leftward velocity, body frame"},
    {"up", "m/s", "commanded upward velocity"},
    {"yaw_rate", "rad/s", "commanded yaw rate"},
    // skystop sessions --csv: one row per stop of a recorded play session (its debrief.json)
    {"session", "", "the session's id (its directory's name)"},
    {"operator", "", "who flew it"},
    {"started", "", "local time the flight started"},
    {"arena", "", "the world, with its forest density when not x1.00"},
    {"stop", "", "the stop's letter in its flight (A, B, ...; as on debrief.png)"},
    {"t_s", "s", "sim time the stop was issued"},
    {"hold_start_s", "s", "sim time the hold after the stop trajectory began (empty: the flight ended first)"},
    {"time_to_release_s", "s", "from the hold's start to the sticks centred (empty: never)"},
    {"time_to_accepted_push_s", "s", "from the hold's start to the first accepted push, control returned (empty: never)"},
    {"refused_pushes", "1", "pushes the hand-back rule refused after the release"},
    {"refused_c_stop", "1", "of them, refused because that way closed on an obstacle (C_stop < beta)"},
    {"refused_always_stop", "1", "of them, refused for an obstacle inside the always-stop distance"},
    {"refused_path", "1", "of them, refused because the swept hull would clip an obstacle"},
    {"refused_ahead", "1", "of them, refused because the monitor would stop the vehicle again at once"},
    {"ended", "", "how the hold ended: control returned, held to the end of the flight, the flight ended during the stop"},
};

}  // namespace

bool DescribeColumn(const std::string& name, ColumnInfo* info) {
  for (const Column& c : kColumns)
    if (name == c.name) {
      *info = {c.unit, c.meaning};
      return true;
    }
  // A swept parameter's column: "safety.beta", "fault.sensor.dropout".
  const size_t dot = name.find('.');
  if (dot != std::string::npos) {
    const ParamDecl* d = FindParam(name.substr(0, dot), name.substr(dot + 1));
    if (d) {
      *info = {d->unit, std::string("the swept parameter: ") + d->meaning};
      return true;
    }
  }
  return false;
}

nlohmann::ordered_json ColumnsJson(const std::string& header_row) {
  nlohmann::ordered_json cols = nlohmann::ordered_json::array();
  std::string row = header_row;
  while (!row.empty() && (row.back() == '\n' || row.back() == '\r')) row.pop_back();
  size_t at = 0;
  while (at <= row.size()) {
    const size_t comma = row.find(',', at);
    const std::string name = row.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    nlohmann::ordered_json c;
    c["name"] = name;
    ColumnInfo info;
    if (DescribeColumn(name, &info)) {
      c["unit"] = info.unit;
      c["meaning"] = info.meaning;
    } else {
      c["unit"] = nullptr;
    }
    cols.push_back(c);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return cols;
}

std::vector<std::string> ColumnNames() {
  std::vector<std::string> names;
  for (const Column& c : kColumns) names.push_back(c.name);
  return names;
}

}  // namespace skystop
