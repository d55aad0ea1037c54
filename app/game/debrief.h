#pragma once
// The debrief of a flight: per safety stop, what the trainee did in the hold that followed.
// DebriefRecorder observes the trial after every Step(); the live game and a replay of its
// session (ReplaySession's on_step) observe the same steps of the same trial, so they give the
// same debrief, byte for byte. Written beside session.json:
//   debrief.json  {"format": "skystop-debrief/1", "dt": s, "stops": [one object per stop]}
//   debrief.png   the flight from above with the stops lettered A, B, C ... (app/figures.h
//                 DrawTrack, the experiment report's track figure)
// Per stop (time order, lettered as on the figure):
//   speed_mps                at the stop (the stop record's)
//   hold_start_s             sim time the hold began (the stop trajectory ended); null when
//                            the flight ended during the stop trajectory
//   time_to_release_s        from the hold's start to the first held step with the sticks
//                            centred (0: already centred); null when never
//   time_to_accepted_push_s  from the hold's start to the first accepted push (control
//                            returned); null when never
//   refused                  refused pushes after the release, by the hand-back rule's reason
//                            (c_stop, always_stop, path, ahead); a run of refused steps is one
//                            push, counted under its first step's reason, so the counts add up
//                            to the summary's stops[*].refusals
// Times are whole control steps: (steps between the two events) * dt.

#include "engine/trial.h"
#include "safety/supervisor.h"

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace skystop::game {

/// The hand-back refusals a debrief counts, in its order: c_stop, always_stop, path, ahead.
constexpr int kRefusalReasons = 4;
/// "c_stop" | "always_stop" | "path" | "ahead" (safety::ToString of the reason).
const char* RefusalKey(int i);
/// The reason in the trainee's words: "that way closed on an obstacle", ...
const char* RefusalPlainWords(int i);

/// One stop of a flight and its hold.
struct StopDebrief {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string letter;            ///< A, B, ... (figures' StopLetter)
  double t_s = kNaN;             ///< sim time the stop was issued (s)
  double speed_mps = kNaN;       ///< speed at the stop (m/s)
  double x_m = kNaN, y_m = kNaN;  ///< where the vehicle was (world frame, m)
  std::string trigger;           ///< the rule that fired: c_stop | always_stop | path
  double trigger_x_m = kNaN, trigger_y_m = kNaN;  ///< the observed point it stopped for (m)
  double hold_start_s = kNaN;    ///< NaN: the flight ended during the stop trajectory
  double time_to_release_s = kNaN;        ///< NaN: the sticks were never centred
  double time_to_accepted_push_s = kNaN;  ///< NaN: control was never returned
  std::array<int, kRefusalReasons> refused{};  ///< refused pushes by reason (RefusalKey order)
  int RefusedTotal() const;
  /// "control returned" | "held to the end of the flight" | "the flight ended during the stop".
  std::string Ending() const;
};

/// A flight's debrief.
struct Debrief {
  double dt = 0;  ///< the control step the times are counted in (s)
  std::vector<StopDebrief> stops;
};

/// Builds a debrief from a trial, one Step() at a time. A plain value: the game keeps a copy
/// in each rewind checkpoint and puts it back with the trial's state.
class DebriefRecorder {
 public:
  /// Call before the first Step() and after every Step() (a call with no new step since the
  /// last only takes the trial's dt).
  void Observe(const Trial& trial);
  const Debrief& debrief() const { return d_; }

 private:
  Debrief d_;
  long last_step_ = 0;
  long hold_step_ = -1;  ///< the current stop's first held step (-1: not held yet)
  safety::Phase last_phase_ = safety::Phase::kFree;
};

/// debrief.json's text (deterministic; null for NaN).
std::string DebriefJson(const Debrief& d);
/// Reads debrief.json strictly: throws InputError "PATH: field 'stops[1].speed_mps': expected
/// ..., got ..." for a missing, mistyped or out-of-range field, or refusal counts that do not
/// add up.
Debrief ReadDebrief(const std::string& path);
/// The first difference between two debriefs ("" when equal): "stop B time_to_release_s
/// recorded 0.4, replayed 0.5".
std::string CompareDebriefs(const Debrief& recorded, const Debrief& replayed);

/// The result screen's lines: a headline and one line per stop (at most max_stops, then how
/// many more are in debrief.json).
std::vector<std::string> DebriefLines(const Debrief& d, size_t max_stops = 5);
/// A stop's refused pushes in words: "2 refused: 1 that way closed on an obstacle, 1 ..."; ""
/// when none.
std::string RefusalSummary(const StopDebrief& s);

/// What debrief.png shows besides the debrief: the arena, the flight's trajectory CSV
/// (state.csv), the safety mode it started in, the object hit ("" none) and the title's words.
struct DebriefFigureInputs {
  const World* world = nullptr;
  std::string state_csv, mode = "on", collided_with, label;
  bool collided = false;
};
/// Draws debrief.png (gnuplot, in a temporary directory that is removed). Returns "" when
/// written, else why not (gnuplot missing or failed); nothing is left at png_path then.
std::string WriteDebriefFigure(const std::string& png_path, const Debrief& d, const DebriefFigureInputs& in);

}  // namespace skystop::game
