// The first-flight tutorial (game.h): its steps, its texts, and the per-operator record that
// it was done. A phase of the game (Phase::kTutorial) with its own flight in a safe setting.
#include "app/game/game.h"

#include "engine/assets.h"
#include "engine/errors.h"
#include "engine/text.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace skystop::game {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kTutorialSpeed = 1.5;  ///< m/s at full stick: slow enough to watch the stop happen
constexpr const char* kTutorialFormat = "skystop-tutorial/1";

std::string TutorialWorld(const GameOptions& o) {
  return o.tutorial_world.empty() ? AssetPath("tutorial_world.yaml") : o.tutorial_world;
}

}  // namespace

const char* TutorialStepName(TutorialStep s) {
  switch (s) {
    case TutorialStep::kWelcome: return "welcome";
    case TutorialStep::kApproach: return "approach";
    case TutorialStep::kLetGo: return "let_go";
    case TutorialStep::kPush: return "push";
    case TutorialStep::kReturned: return "returned";
    case TutorialStep::kDone: return "done";
  }
  return "?";
}

std::string TutorialFile(const std::string& root, const std::string& op) {
  return (fs::path(root) / op / "tutorial.json").string();
}

bool TutorialDone(const std::string& root, const std::string& op) {
  const std::string path = TutorialFile(root, op);
  if (!fs::exists(path)) return false;
  const std::string text = ReadInputFile(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(path + ": corrupt or truncated JSON (" + std::string(e.what()) + ")");
  }
  auto bad = [&](const char* field, const std::string& expected) {
    const std::string got = j.is_object() && j.contains(field) ? ", got " + EscapeForTerminal(j[field].dump()) : ", but it is missing";
    throw InputError(path + ": field '" + field + "': expected " + expected + got);
  };
  if (!j.is_object()) throw InputError(path + ": expected a JSON object");
  if (!j.contains("format") || j["format"] != kTutorialFormat) bad("format", std::string("\"") + kTutorialFormat + "\"");
  if (!j.contains("operator") || j["operator"] != op) bad("operator", "\"" + EscapeForTerminal(op) + "\" (the directory's operator)");
  if (!j.contains("outcome") || (j["outcome"] != "completed" && j["outcome"] != "skipped"))
    bad("outcome", "\"completed\" or \"skipped\"");
  if (!j.contains("when") || !j["when"].is_string()) bad("when", "a local time \"YYYY-mm-dd HH:MM:SS\" or \"\"");
  return true;
}

void RecordTutorial(const std::string& root, const std::string& op, const std::string& outcome, const std::string& when) {
  std::error_code ec;
  fs::create_directories(fs::path(root) / op, ec);
  if (ec) throw std::runtime_error("cannot create " + (fs::path(root) / op).string() + ": " + ec.message());
  json j;
  j["format"] = kTutorialFormat;
  j["operator"] = op;
  j["outcome"] = outcome;
  j["when"] = when;
  WriteFileAtomic(TutorialFile(root, op), j.dump(2) + "\n");
}

void Game::BeginTutorialIfDue() {
  using T = GameOptions::Tutorial;
  const bool due = opt_.tutorial == T::kOn || (opt_.tutorial == T::kAuto && !opt_.sessions_root.empty() &&
                                                !TutorialDone(opt_.sessions_root, opt_.operator_name));
  if (!due) return;
  tut_world_ = LoadWorld(TutorialWorld(opt_), opt_.seed);
  phase_ = Phase::kTutorial;
  EnterTutorialStep(TutorialStep::kWelcome);
}

void Game::EnterTutorialStep(TutorialStep s) {
  tut_step_ = s;
  tut_history_.push_back(s);
}

void Game::StartTutorialFlight() {
  // StartFlight() in the tutorial phase flies TutorialConfig()'s safe setting.
  StartFlight();
  EnterTutorialStep(TutorialStep::kApproach);
}

TrialConfig Game::TutorialConfig() const {
  // Safety on, slow, no --set or fault (a what-if has no place in a first lesson).
  TrialConfig c = MakeTrialConfig(TutorialWorld(opt_), "player", safety::Method::kOn, opt_.seed, 0, {});
  c.world = tut_world_;
  c.vehicle.teleop.forward_speed = kTutorialSpeed;
  c.vehicle.teleop.lateral_speed = kTutorialSpeed;
  return c;
}

void Game::EndTutorial(bool skipped) {
  notice_ = skipped ? "tutorial skipped: it will not be shown again" : "tutorial completed: fly to the goal";
  if (!opt_.sessions_root.empty()) {
    try {
      RecordTutorial(opt_.sessions_root, opt_.operator_name, skipped ? "skipped" : "completed",
                     opt_.started ? opt_.started() : "");
    } catch (const std::exception& e) {
      notice_ = std::string("tutorial NOT remembered: ") + e.what();
    }
  } else {
    notice_ += " (flights are not recorded: it is not remembered)";
  }
  notice_until_ = clock_ + 6.0;
  trial_.reset();
  rig_.Reset();
  EnterTutorialStep(TutorialStep::kDone);
  Enter(Phase::kStart);
}

void Game::TutorialInput(const InputFrame& in, double frame_dt) {
  for (Action a : in.actions) {
    if (a == Action::kSkipTutorial || a == Action::kCancel) {
      EndTutorial(true);
      return;
    }
    if (a == Action::kCamera) NextCamera();
    if (a == Action::kConfirm && tut_step_ == TutorialStep::kWelcome) {
      StartTutorialFlight();
      return;
    }
    if (a == Action::kConfirm && tut_step_ == TutorialStep::kReturned) {
      EndTutorial(false);
      return;
    }
  }
  if (tut_step_ == TutorialStep::kWelcome) return;
  FlightStep(in, frame_dt);
  // Each step advances on what the trainee did, read from the flight's debrief (a frame of
  // many physics steps may complete more than one).
  const Debrief& d = debrief_.debrief();
  bool released = false, returned = false;
  for (const StopDebrief& s : d.stops) {
    released = released || std::isfinite(s.time_to_release_s);
    returned = returned || std::isfinite(s.time_to_accepted_push_s);
  }
  if (tut_step_ == TutorialStep::kApproach && !d.stops.empty()) EnterTutorialStep(TutorialStep::kLetGo);
  if (tut_step_ == TutorialStep::kLetGo && released) EnterTutorialStep(TutorialStep::kPush);
  if (tut_step_ == TutorialStep::kPush && returned) EnterTutorialStep(TutorialStep::kReturned);
  if (trial_->Done() && tut_step_ != TutorialStep::kReturned) {  // out of the hall, or out of time: again
    notice_ = "the flight ended (" + trial_->Summary().outcome + "): the tutorial starts its flight again";
    notice_until_ = clock_ + 4.0;
    StartTutorialFlight();
  }
}

std::vector<std::string> Game::TutorialText() const {
  const std::string skip = "K or Esc/B: skip the tutorial";
  switch (tut_step_) {
    case TutorialStep::kWelcome:
      return {"FIRST FLIGHT",
              "a short guided flight: the safety net stops you, and you fly on",
              "",
              "1. fly forward at the wall ahead: the net stops you before it",
              "2. let go of the sticks: centre them while the net holds you",
              "3. push a way the net accepts (a green arrow): back, or to a side",
              "4. control returned: you fly again",
              "",
              "Enter/A: begin   " + skip + " (it is not shown again)",
              "operator " + opt_.operator_name};
    case TutorialStep::kApproach:
      return {"TUTORIAL 1/4: fly forward at the wall ahead (W / right stick up): the safety net will stop you", skip};
    case TutorialStep::kLetGo:
      return {"TUTORIAL 2/4: stopped. Let go of the sticks: centre them; the net holds you in place", skip};
    case TutorialStep::kPush: {
      std::vector<std::string> t = {
          "TUTORIAL 3/4: sticks centred. Push where an arrow is green: back, or to a side", skip};
      const StopDebrief& s = debrief_.debrief().stops.back();
      if (s.RefusedTotal() > 0) t.insert(t.begin() + 1, "that push was refused: " + RefusalSummary(s) + "; try another way");
      return t;
    }
    case TutorialStep::kReturned:
      return {"TUTORIAL 4/4: control returned: you fly again. Enter/A: finish the tutorial", skip};
    case TutorialStep::kDone: break;
  }
  return {};
}

}  // namespace skystop::game
