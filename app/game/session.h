#pragma once
// Training sessions: every flight of `skystop play` is recorded under
// $XDG_DATA_HOME/skystop/sessions/<operator>/<YYYYmmdd-HHMMSS-seed>/ (default
// ~/.local/share/skystop/sessions/...):
//   session.json  what was flown: world, seed, safety, operator, max speed, steps, the
//                 skystop version and FNV-1a hashes of the world and asset files, and
//                 safety_changes: [{"step": k, "safety": m}] for each mid-flight toggle
//                 (requested before physics step k; absent in older sessions: none)
//   inputs.csv    one row per physics step: step,forward,left,up,yaw_rate (the exact
//                 StickCommand given to the Trial, %.17g so it reads back bit for bit)
//   state.csv     the trajectory at 50 Hz (WriteTrajectoryCsv)
//   summary.json  the trial summary (SummaryJson)
//   debrief.json  per stop, what the trainee did in the hold (debrief.h); debrief.png the
//                 flight from above, stops lettered (sessions recorded before debriefs have
//                 neither: `skystop replay ID --write-debrief` computes them from inputs.csv)
// Replays re-fly inputs.csv through a ReplayPilot; the same build gives the same summary.

#include "app/game/debrief.h"
#include "engine/pilots.h"
#include "engine/trial.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <limits>
#include <string>
#include <vector>

namespace skystop::game {

/// session.json.
struct SessionInfo {
  std::string format = "skystop-session/1";
  std::string version;     ///< skystop version that recorded it
  std::string operator_name;
  std::string world;       ///< as given to LoadWorld (name or path)
  std::string world_name;  ///< World::name
  std::string world_file;  ///< the resolved file
  std::string world_hash;  ///< FNV-1a 64 of the world file, hex
  std::vector<std::pair<std::string, std::string>> assets;  ///< (file name, hash)
  std::string safety = "on";
  uint64_t seed = 0;
  double max_speed = 2.0;  ///< full-stick forward/lateral speed (m/s)
  double max_time = 0;     ///< the trial's time limit (s)
  double dt = 0;           ///< physics step (s)
  long steps = 0;          ///< physics steps flown
  bool aborted = false;    ///< ended by the player (restart / quit) rather than by the trial
  std::string input;       ///< "keyboard", "gamepad (...)", "script"
  std::string started;     ///< local time, "YYYY-mm-dd HH:MM:SS"
  double forest_density = 1.0;  ///< the start screen's scale on the trunk count
  /// Mid-flight safety toggles: (steps flown when requested, method), in order.
  std::vector<std::pair<long, std::string>> safety_changes;
  /// The `--set` in force, canonical "SECTION.KEY=VALUE" (session.json key `overrides`, an
  /// object of "SECTION.KEY": value; optional: older sessions had none).
  std::vector<std::string> overrides;
  /// Times the player rewound after a collision (session.json `rewinds`, optional). The
  /// inputs are the flight as finally flown: what was rewound over is not in them.
  int rewinds = 0;
  /// The game's score of the flight (game.h) and its progress to the goal (session.json
  /// `score`, `progress`; optional: older sessions have neither, -1 / NaN here).
  long score = -1;
  double progress = std::numeric_limits<double>::quiet_NaN();
};

/// A loaded session directory.
struct Session {
  std::string dir;
  SessionInfo info;
  std::vector<StickCommand> inputs;  ///< empty unless loaded with inputs
  std::string summary_json;          ///< summary.json as stored
  // Figures from summary.json:
  std::string outcome;
  double time_s = 0, mean_speed_mps = 0, min_obstacle_distance_m = 0;
  int stops = 0;
  bool collided = false;
  /// debrief.json, read strictly when the session has one (older sessions do not).
  bool has_debrief = false;
  Debrief debrief;
};

/// The sessions root: $XDG_DATA_HOME/skystop/sessions or ~/.local/share/skystop/sessions.
std::string SessionsRoot();
/// FNV-1a 64 of a file's bytes as 16 hex digits ("" if unreadable).
std::string FileHash(const std::string& path);
/// skystop's version string.
const char* Version();

/// Fills the world/asset/version fields of a SessionInfo for a trial config.
SessionInfo DescribeTrial(const TrialConfig& config, const std::string& world_arg,
                          const std::string& operator_name, double max_speed);

/// Writes a session directory under root/<operator>/<stamp>-<seed>[-k]/ and returns its path.
/// `stamp` is "YYYYmmdd-HHMMSS" (the caller owns the clock). Throws on I/O failure. `extra`
/// (optional) adds files to the staged directory (its path given) before it is published, so
/// that they appear with the session or not at all.
std::string WriteSession(const std::string& root, const std::string& stamp, const SessionInfo& info,
                         const std::vector<StickCommand>& inputs, const Trial& trial,
                         const std::function<void(const std::string& dir)>& extra = {});

/// Writes DIR/debrief.json and DIR/debrief.png (the flight's track from DIR/state.csv over the
/// trial's world, the stops lettered) for a flight. Returns "" when both were written, else why
/// the figure was not (gnuplot); a failure to write the JSON throws.
std::string WriteDebriefFiles(const std::string& dir, const Debrief& d, const SessionInfo& info, const Trial& trial);

/// The session directory for `id_or_dir`: a directory as given, else a session id (its
/// directory's name, as `skystop sessions` lists it) under root/<operator>/. Throws
/// InputError when there is none or more than one.
std::string FindSession(const std::string& root, const std::string& id_or_dir);

/// Loads a session directory; throws InputError naming the file and line on a corrupt or
/// truncated file. `with_inputs`: also reads inputs.csv (and checks it has `steps` rows).
Session LoadSession(const std::string& dir, bool with_inputs);

/// The arena as the training log groups it: the world's name, with " x0.50" for a thinned
/// or thickened forest (another arena as far as times go).
std::string ArenaLabel(const SessionInfo& info);
/// The safety modes the flight flew, in order: "on", or "on>off" after a toggle.
std::string ModesFlown(const SessionInfo& info);

/// All sessions under root (one operator, or all when empty), oldest first. Throws InputError
/// on a corrupt session.
std::vector<Session> ListSessions(const std::string& root, const std::string& operator_name);

/// Plays recorded stick commands back, one per step (zero after the end).
class ReplayPilot : public Pilot {
 public:
  explicit ReplayPilot(std::vector<StickCommand> inputs) : inputs_(std::move(inputs)) {}
  std::string Kind() const override { return "player"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<ReplayPilot>(*this); }
  StickCommand Command(const PilotView&) override {
    return next_ < inputs_.size() ? inputs_[next_++] : StickCommand{};
  }

 private:
  std::vector<StickCommand> inputs_;
  size_t next_ = 0;
};

/// Re-flies a session: the same config, its inputs, aborted at the recorded step if it was.
/// Returns the trial (finished). Throws InputError for a bad session.
/// `extra`: the replay's own --set, over the recorded ones (same key: the replay's wins).
std::unique_ptr<Trial> ReplaySession(const Session& s, std::function<void(const Trial&)> on_step = {},
                                     const Overrides& extra = {});

/// Compares two summary JSON texts ignoring stops[*].plan_time_us and top-level fields the
/// recording does not have (added by a newer build; safety_changes excepted). Returns ""
/// when equal, else "field X recorded A, replayed B" for the first difference.
std::string CompareSummaries(const std::string& recorded, const std::string& replayed);

}  // namespace skystop::game
