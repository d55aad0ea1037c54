#pragma once
// The game of `skystop play`, without the window: a start screen, a 3-2-1 countdown, the
// flight, a result screen, pause, restart and next arena. Update() takes one frame's input
// and the frame's duration (wall time live, exactly 1/60 s under a script) and advances the
// fixed-step Trial by whole steps from an accumulator; BuildFrame() fills the abstract scene
// (vehicle pose interpolated between the last two steps) with the HUD.
//
// Score (result screen, with its breakdown; recorded in session.json):
//   ended by the player (Esc, restart, quit): 0, "quit: no score";
//   else max(1, round( 1000 [goal reached]
//                    +    5 * (time limit - time) [goal reached]     faster is better
//                    +  400 * progress                              of the way to the goal
//                    +  100 * mean speed (m/s)
//                    -  300 * collisions
//                    -   25 * safety stops ))
// so a flight flown to its end always outscores one quit, and a timeout that got far
// outscores one that did not. progress: 1 - (closest distance to the goal's sphere) /
// (the start's distance to it), in [0, 1].
//
// Rewind: after a collision the result screen offers to go back kRewindSeconds (Backspace,
// the pad's left shoulder): the trial's saved state from then is restored (Trial::Restore,
// bit for bit), the recorded inputs cut back to it, and the flight waits paused. The session
// then recorded is the flight as finally flown (it replays exactly) with its rewinds counted.
//
// Debrief: every step of a flight is observed by a DebriefRecorder (debrief.h); the result
// screen lists each stop's release and hand-back times and refused pushes, and the session
// holds debrief.json and debrief.png (the replay of the session computes the same).
//
// Tutorial (Phase::kTutorial, tutorial.cpp): a guided first flight in assets/tutorial_world.yaml
// (one wall ahead, safety on, 1.5 m/s) whose steps advance on what the trainee does: fly at
// the wall until the net stops you, let go of the sticks, push an accepted way until control
// returns, then Enter. K (and Esc / B) skips it. Completed or skipped, it is remembered per
// operator in the sessions root (SESSIONS/<operator>/tutorial.json) and not offered again.

#include "app/game/input.h"
#include "app/game/session.h"
#include "app/game/sound.h"
#include "app/trial_frame.h"
#include "engine/render/scene.h"
#include "engine/render/scene_builder.h"
#include "engine/trial.h"

#include <array>
#include <deque>
#include <limits>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace skystop::game {

constexpr double kRewindSeconds = 3.0;
constexpr double kCheckpointPeriod = 0.5;  ///< s of sim between the states kept for a rewind
/// After a collision the result screen replays the last this-many seconds before it, on a
/// loop, from a camera that sees the contact point (CollisionCamera).
constexpr double kCollisionReplaySeconds = 2.0;

/// Constant settings of a game.
struct GameOptions {
  std::vector<std::string> arenas = BuiltinWorlds();  ///< cycled by "next arena"
  int arena = 0;                 ///< index into arenas
  safety::Method safety = safety::Method::kOn;  ///< the first flight's; the toggle cycles AllMethods()
  double max_speed = 2.0;        ///< full-stick forward / lateral speed (m/s)
  double forest_density = 1.0;   ///< scale on a forest arena's trunk count (0.25 .. 2)
  uint64_t seed = 1;
  std::string operator_name = "player";
  std::string sessions_root;     ///< "" : do not record
  std::function<std::string()> stamp;  ///< "YYYYmmdd-HHMMSS" for session names (wall clock)
  std::function<std::string()> started;  ///< "YYYY-mm-dd HH:MM:SS"
  int max_steps_per_frame = 25;  ///< catch-up cap (0.1 s of sim per frame)
  double countdown = 3.0;        ///< s
  double max_time = 0;           ///< flight time limit (s); 0: the world's
  Overrides overrides;           ///< `--set` (vehicle, sensor, safety; operator.* is refused)
  bool legend = false;           ///< the safety overlay's legend shown at start (L toggles)
  bool mute = false;             ///< the sound muted at start (M toggles)
  /// The first-flight tutorial: kAuto shows it unless the operator's tutorial file in
  /// sessions_root says it was completed or skipped (never without a sessions root: it could
  /// not be remembered); kOn shows it anyway.
  enum class Tutorial { kOff, kAuto, kOn };
  Tutorial tutorial = Tutorial::kOff;
  std::string tutorial_world;  ///< the tutorial's arena file ("": assets/tutorial_world.yaml)
};

/// SESSIONS/<operator>/tutorial.json, the record that an operator went through the tutorial.
std::string TutorialFile(const std::string& sessions_root, const std::string& operator_name);
/// Whether the operator's tutorial file says it was done ("completed" or "skipped"); false
/// when there is none. Throws InputError naming the file and field when it is corrupt.
bool TutorialDone(const std::string& sessions_root, const std::string& operator_name);
/// Writes the operator's tutorial file: outcome "completed" | "skipped", at local time `when`.
void RecordTutorial(const std::string& sessions_root, const std::string& operator_name, const std::string& outcome,
                    const std::string& when);

/// The tutorial's steps, in order.
enum class TutorialStep { kWelcome, kApproach, kLetGo, kPush, kReturned, kDone };
const char* TutorialStepName(TutorialStep s);

/// The phases of the game.
enum class Phase { kStart, kCountdown, kFlight, kPaused, kResult, kQuit, kTutorial };
const char* PhaseName(Phase p);

/// The live pilot: the latest stick state, scaled to the full-stick speeds. Its copies (in
/// a saved trial state) read the same sticks.
class LivePilot : public Pilot {
 public:
  explicit LivePilot(std::shared_ptr<StickCommand> source) : cmd_(std::move(source)) {}
  std::string Kind() const override { return "player"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<LivePilot>(*this); }
  StickCommand Command(const PilotView&) override { return *cmd_; }

 private:
  std::shared_ptr<StickCommand> cmd_;
};

/// Sticks in [-1, 1] to a StickCommand: forward/lateral at max_speed, the rest at teleop's.
StickCommand ScaleSticks(const Sticks& s, const TeleopParams& teleop, double max_speed);

/// A finished flight's score and its breakdown (see the file comment).
struct ScoreCard {
  struct Term {
    std::string what;  ///< "goal reached", "time bonus", "progress 62 %", ...
    long points;
  };
  std::vector<Term> terms;  ///< in the order of the formula; none for a quit flight
  long total = 0;
  bool quit = false;
};
ScoreCard ScoreFlight(const TrialSummary& s, double max_time, double progress, bool quit);
/// progress of a trial towards its goal (see the file comment), from its trajectory.
double GoalProgress(const Trial& trial);

class Game {
 public:
  /// Loads the first arena; throws InputError for a bad arena file or option.
  explicit Game(GameOptions options);
  ~Game();

  /// One frame: handles the actions, then advances the sim by frame_dt (flight only).
  void Update(const InputFrame& in, double frame_dt);
  /// Fills *scene for a width x height frame.
  void BuildFrame(int width, int height, render::Scene* scene);

  Phase phase() const { return phase_; }
  const Trial* trial() const { return trial_.get(); }
  /// Every phase entered so far, in order (for tests and logs).
  const std::vector<Phase>& history() const { return history_; }
  /// Session directories written so far.
  const std::vector<std::string>& sessions() const { return sessions_; }
  /// The HUD lines of the last BuildFrame (the game's own: screen_text() has them all).
  const std::vector<std::string>& hud() const { return hud_; }
  /// Every text on the screen in the last BuildFrame (HUD, guidance, legend, gauge).
  const std::vector<std::string>& screen_text() const { return screen_; }
  bool legend() const { return legend_; }
  render::CameraMode camera() const { return rig_.mode(); }
  const GameOptions& options() const { return opt_; }
  /// The sound cues of the last Update, each at the game time of the step it happened in.
  const std::vector<CueEvent>& cues() const { return cues_; }
  /// The game clock: the sum of the frames' durations (s).
  double clock() const { return clock_; }
  bool muted() const { return muted_; }
  /// Steps taken in the last Update.
  int last_steps() const { return last_steps_; }
  /// Ends any flight (recording it) and quits.
  void Quit();
  /// True on the result screen of a collision with a state kept to go back to.
  bool CanRewind() const;
  /// Rewinds made in this flight.
  int rewinds() const { return rewinds_; }
  /// On the result screen of a collision: the sim time of the replayed frame (NaN otherwise).
  double replay_t() const { return replay_t_; }
  /// A video of the last flight asked for on the result screen (its session directory;
  /// "" when none): the caller renders it (skystop replay) and says how it went.
  std::string TakeVideoRequest();
  void SetVideoStatus(const std::string& status) { video_status_ = status; }
  /// The score of the last finished flight.
  const ScoreCard& score() const { return score_; }
  /// The debrief of the current or last flight (debrief.h).
  const Debrief& debrief() const { return debrief_.debrief(); }
  /// The tutorial's step (kDone once it is over or when it was not shown).
  TutorialStep tutorial_step() const { return tut_step_; }
  /// Every tutorial step entered, in order (for tests).
  const std::vector<TutorialStep>& tutorial_history() const { return tut_history_; }

 private:
  void Enter(Phase p);
  void LoadArena();
  void StartCountdown();
  void StartFlight();
  void EndFlight(bool aborted);
  void KeepCheckpoint();
  void Rewind();
  // Update() by phase.
  void MenuInput(const InputFrame& in);
  void CountdownInput(const InputFrame& in, double frame_dt);
  void FlightInput(const InputFrame& in, double frame_dt);  ///< flight and paused
  void ResultInput(const InputFrame& in);
  void ToggleSafety();
  void NextCamera();
  void FlightStep(const InputFrame& in, double frame_dt);
  std::vector<std::string> FlightHud() const;
  void CollisionReplay(render::FrameInput* in);  ///< the result screen's view of the hit
  /// The phase's screen (start menu, countdown, result) into in->panel, hud_ cleared where a
  /// screen replaces the flight HUD.
  void FillScreen(render::FrameInput* in);

  GameOptions opt_;
  Phase phase_ = Phase::kStart;
  std::vector<Phase> history_;
  World world_;               ///< the arena on the start screen
  TrialConfig config_;
  std::unique_ptr<Trial> trial_;
  /// What the live pilot reads (the trial's pilot and any saved copy of it).
  std::shared_ptr<StickCommand> sticks_ = std::make_shared<StickCommand>();
  std::vector<StickCommand> inputs_;
  std::vector<std::pair<long, std::string>> safety_changes_;  ///< mid-flight toggles of this flight
  std::string input_source_;
  double acc_ = 0;            ///< wall (or scripted) time not yet simulated
  double countdown_left_ = 0;
  int menu_row_ = 0;
  int last_steps_ = 0;
  std::string notice_;        ///< transient message
  double notice_until_ = 0;   ///< in game clock
  double clock_ = 0;          ///< game clock (sum of frame_dt)
  std::string input_message_;
  bool legend_ = false;
  bool muted_ = false;
  std::vector<CueEvent> cues_;
  CueWatch cue_watch_;
  app::GuidanceCache guidance_cache_;
  ScoreCard score_;
  /// The vehicle's poses over the last kCollisionReplaySeconds of flight, for the replay.
  struct Pose {
    double t;
    Eigen::Vector3d p_W;
    Eigen::Quaterniond q_WB;
    std::array<double, 4> rotor;
  };
  std::deque<Pose> recent_;
  double replay_clock_ = 0;
  double replay_t_ = std::numeric_limits<double>::quiet_NaN();  ///< game time on the result screen (drives the replay loop)
  std::string best_;  ///< the start screen's personal best in this arena and mode
  std::string video_request_, video_status_;
  std::string last_session_;  ///< the session the last flight was recorded in ("" : none)
  void UpdateBest();
  // The tutorial (tutorial.cpp).
  void BeginTutorialIfDue();  ///< from the constructor: the first phase is the tutorial's
  void StartTutorialFlight();
  TrialConfig TutorialConfig() const;
  void TutorialInput(const InputFrame& in, double frame_dt);
  void EnterTutorialStep(TutorialStep s);
  void EndTutorial(bool skipped);
  std::vector<std::string> TutorialText() const;
  TutorialStep tut_step_ = TutorialStep::kDone;
  std::vector<TutorialStep> tut_history_;
  World tut_world_;
  std::vector<std::string> screen_;
  // Interpolation between the last two steps.
  Eigen::Vector3d prev_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond prev_q_ = Eigen::Quaterniond::Identity();
  render::CameraRig rig_;
  std::vector<Eigen::Vector3d> track_;
  std::vector<Eigen::Vector3f> voxels_;
  size_t voxels_seen_ = 0;
  double next_track_t_ = 0;
  std::vector<std::string> result_lines_;
  std::vector<std::string> hud_;
  std::vector<std::string> sessions_;
  /// A state to rewind to, with what the game had recorded by then.
  struct Checkpoint {
    TrialState state;
    size_t inputs, safety_changes, track;
    double next_track_t;
    DebriefRecorder debrief;
  };
  std::deque<std::unique_ptr<Checkpoint>> checkpoints_;  ///< every kCheckpointPeriod over the last few seconds
  double next_checkpoint_t_ = 0;
  int rewinds_ = 0;
  DebriefRecorder debrief_;  ///< the flight's debrief, step by step
};

}  // namespace skystop::game
