// `skystop replay SESSION_DIR` (re-fly a recorded flight, compare its summary, optionally
// render it) and `skystop sessions` (the training log: every flight, the trend, best times).
#include "app/campaign.h"
#include "app/commands.h"
#include "app/io.h"
#include "app/game/session.h"
#include "app/video_capture.h"
#include "engine/csv.h"
#include "engine/errors.h"
#include "engine/text.h"
#include "engine/param_table.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <tuple>
#include <memory>
#include <string>

namespace skystop::app {
namespace {

namespace fs = std::filesystem;

struct ReplayOptions {
  std::string dir, root, video;
  VideoOptions video_opts;
  bool quiet = false, write_debrief = false;
  std::vector<std::string> sets, faults;
};

// Text from a session file as it may reach the terminal (ESC and OSC sequences escaped).
std::string T(const std::string& text) { return EscapeForTerminal(text); }

int Replay(const ReplayOptions& o) {
  try {
    const Overrides extra = ParseSetsAndFaults(o.sets, o.faults);
    if (o.write_debrief && !extra.empty())
      throw InputError("--write-debrief: not with --set or --fault (a what-if is not the recorded flight)");
    for (const Override& v : extra)
      if (v.section == "operator") throw InputError("--set " + v.Text() + ": operator.* does not apply to a replay (the pilot is the recording)");
    const std::string dir = game::FindSession(o.root.empty() ? game::SessionsRoot() : o.root, o.dir);
    const game::Session s = game::LoadSession(dir, true);
    // The engine's files may have changed since the recording: say so before re-flying.
    const game::SessionInfo now =
        game::DescribeTrial(TrialConfig{}, s.info.world, s.info.operator_name, s.info.max_speed);
    for (const auto& a : s.info.assets)
      for (const auto& b : now.assets)
        if (a.first == b.first && a.second != b.second)
          std::fprintf(stderr, "skystop replay: note: assets/%s changed since the recording\n", T(a.first).c_str());
    std::unique_ptr<VideoCapture> video;
    game::DebriefRecorder debrief;
    auto on_step = [&](const Trial& t) {
      debrief.Observe(t);
      ThrowIfInterrupted(o.video.empty() ? "nothing was written" : "nothing was written (the video's temporary is removed)");
      if (o.video.empty()) return;
      if (!video) {
        VideoOptions vo = o.video_opts;
        vo.mp4 = o.video;
        vo.progress = !o.quiet;
        vo.operator_name = s.info.operator_name;  // the HUD names who flew it
        video = std::make_unique<VideoCapture>(vo, t);
        if (vo.around_stops > 0) video->AroundStops(game::ReplaySession(s, {}, extra)->Summary());
      }
      video->Frame(t);
    };
    const std::unique_ptr<Trial> trial = game::ReplaySession(s, on_step, extra);
    if (video) video->Finish();
    const TrialSummary& r = trial->Summary();
    std::printf("replayed %s: %s, %s, safety %s, seed %llu: %s in %.2f s, %zu stops\n", T(dir).c_str(),
                T(s.info.operator_name).c_str(), T(r.world).c_str(), T(r.safety).c_str(),
                static_cast<unsigned long long>(r.seed), T(r.outcome).c_str(), r.time_s, r.stops.size());
    const std::string diff = game::CompareSummaries(s.summary_json, SummaryJson(r, 2));
    if (diff.empty()) {
      std::printf("replay matches\n");
    } else {
      std::printf("replay diverged\n");
      std::fprintf(stderr, "replay DIVERGED: %s\n", diff.c_str());
    }
    // The debrief: the recorded one is compared; a session from before debriefs gets one
    // computed from its inputs with --write-debrief (only from a replay that matches).
    if (s.has_debrief) {
      const std::string ddiff = game::CompareDebriefs(s.debrief, debrief.debrief());
      if (ddiff.empty()) std::printf("debrief matches\n");
      else std::printf("debrief diverged: %s\n", T(ddiff).c_str());
      if (o.write_debrief) std::printf("debrief.json is already there: compared, not rewritten\n");
    } else if (!o.write_debrief) {
      std::printf("debrief: none recorded (a session from before debriefs; --write-debrief computes it)\n");
    } else if (!diff.empty()) {
      std::fprintf(stderr, "skystop replay: --write-debrief: not written: the replay diverged from the recording\n");
      return 1;
    } else {
      const std::string note = game::WriteDebriefFiles(dir, debrief.debrief(), s.info, *trial);
      std::printf("debrief written: %s/debrief.json\n", T(dir).c_str());
      if (note.empty()) std::printf("debrief written: %s/debrief.png\n", T(dir).c_str());
      else std::fprintf(stderr, "skystop replay: debrief.png not drawn: %s\n", note.c_str());
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop replay: %s\n", e.what());
    return 2;
  }
}

struct SessionsOptions {
  std::string op, root;
  bool json = false, csv = false;
};

std::string Id(const game::Session& s) { return fs::path(s.dir).filename().string(); }

std::string ScoreText(long score) { return score >= 0 ? std::to_string(score) : "--"; }

/// The per-arena-and-mode trend: the first half of a group's flights against the second.
void PrintTrend(const std::vector<game::Session>& all) {
  std::map<std::pair<std::string, std::string>, std::vector<const game::Session*>> groups;
  for (const game::Session& s : all) groups[{game::ArenaLabel(s.info), game::ModesFlown(s.info)}].push_back(&s);
  std::printf("\ntrend per arena and safety mode (its first half of flights -> its second half)\n");
  std::printf("%-16s  %-14s  %7s  %-16s  %-18s  %-16s\n", "arena", "safety", "flights", "mean score",
              "collisions/flight", "interventions/min");
  for (const auto& group : groups) {
    const auto& key = group.first;
    const std::vector<const game::Session*>& v = group.second;  // (a lambda below reads it)
    struct Fig {
      double score = 0, hits = 0, per_min = 0;
      int scored = 0;
    };
    auto figures = [&](size_t a, size_t b) {
      Fig f;
      double t = 0, st = 0;
      for (size_t i = a; i < b; ++i) {
        t += v[i]->time_s;
        st += v[i]->stops;
        f.hits += v[i]->collided ? 1 : 0;
        if (v[i]->info.score >= 0) {
          f.score += static_cast<double>(v[i]->info.score);
          ++f.scored;
        }
      }
      f.hits /= static_cast<double>(b - a);
      f.per_min = t > 0 ? st / (t / 60) : 0;
      if (f.scored) f.score /= f.scored;
      return f;
    };
    char sc[40], hi[40], pm[40];
    if (v.size() >= 2) {
      const size_t half = v.size() / 2;
      const Fig a = figures(0, half), b = figures(half, v.size());
      if (a.scored && b.scored) std::snprintf(sc, sizeof sc, "%.0f -> %.0f", a.score, b.score);
      else std::snprintf(sc, sizeof sc, "--");
      std::snprintf(hi, sizeof hi, "%.2f -> %.2f", a.hits, b.hits);
      std::snprintf(pm, sizeof pm, "%.2f -> %.2f", a.per_min, b.per_min);
    } else {
      const Fig a = figures(0, v.size());
      if (a.scored) std::snprintf(sc, sizeof sc, "%.0f", a.score);
      else std::snprintf(sc, sizeof sc, "--");
      std::snprintf(hi, sizeof hi, "%.2f", a.hits);
      std::snprintf(pm, sizeof pm, "%.2f", a.per_min);
    }
    std::printf("%-16s  %-14s  %7zu  %-16s  %-18s  %-16s\n", T(key.first).c_str(), T(key.second).c_str(), v.size(), sc, hi, pm);
  }
}

/// Personal bests: per operator, arena and safety mode, the best score and the best time.
void PrintBests(const std::vector<game::Session>& all) {
  struct Best {
    long score = -1;
    double t = INFINITY;
    std::string score_id, time_id;
  };
  std::map<std::tuple<std::string, std::string, std::string>, Best> bests;
  for (const game::Session& s : all) {
    Best& b = bests[{s.info.operator_name, game::ArenaLabel(s.info), game::ModesFlown(s.info)}];
    if (s.info.score > b.score) {
      b.score = s.info.score;
      b.score_id = Id(s);
    }
    if (s.outcome == "success" && s.time_s < b.t) {
      b.t = s.time_s;
      b.time_id = Id(s);
    }
  }
  std::printf("\npersonal bests per arena and safety mode\n%-10s  %-16s  %-14s  %10s  %-18s  %9s  %s\n", "operator",
              "arena", "safety", "best score", "(session)", "best time", "(session)");
  for (const auto& [key, b] : bests) {
    const auto& [who, arena, mode] = key;
    char t[24] = "--";
    if (std::isfinite(b.t)) std::snprintf(t, sizeof t, "%.2f s", b.t);
    std::printf("%-10s  %-16s  %-14s  %10s  %-18s  %9s  %s\n", T(who).c_str(), T(arena).c_str(), T(mode).c_str(),
                ScoreText(b.score).c_str(), T(b.score_id).c_str(), t, T(b.time_id).c_str());
  }
}

const char* const kNoDebrief = "recorded before debriefs: skystop replay ID --write-debrief computes it from its inputs";

nlohmann::ordered_json Num(double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); }

/// `sessions --json`: every session with its stops from debrief.json. Strings from the files
/// leave as JSON escapes (ensure_ascii): the values parse back exactly, and no control,
/// format or non-ASCII character reaches the terminal raw.
void PrintJson(const std::string& root, const std::vector<game::Session>& all) {
  using nlohmann::ordered_json;
  ordered_json out;
  out["format"] = "skystop-sessions/1";
  out["root"] = root;
  ordered_json list = ordered_json::array();
  for (const game::Session& s : all) {
    ordered_json j;
    j["id"] = Id(s);
    j["dir"] = s.dir;
    j["operator"] = s.info.operator_name;
    j["started"] = s.info.started;
    j["arena"] = game::ArenaLabel(s.info);
    j["safety"] = game::ModesFlown(s.info);
    j["outcome"] = s.outcome;
    j["aborted"] = s.info.aborted;
    j["time_s"] = s.time_s;
    j["stops_issued"] = s.stops;
    j["collided"] = s.collided;
    j["score"] = s.info.score >= 0 ? ordered_json(s.info.score) : ordered_json(nullptr);
    j["debrief"] = s.has_debrief ? ordered_json("debrief.json") : ordered_json(nullptr);
    if (!s.has_debrief) {
      j["debrief_missing"] = kNoDebrief;
      j["stops"] = nullptr;
    } else {
      ordered_json stops = ordered_json::array();
      for (const game::StopDebrief& d : s.debrief.stops) {
        ordered_json st;
        st["stop"] = d.letter;
        st["t_s"] = Num(d.t_s);
        st["speed_mps"] = Num(d.speed_mps);
        st["hold_start_s"] = Num(d.hold_start_s);
        st["time_to_release_s"] = Num(d.time_to_release_s);
        st["time_to_accepted_push_s"] = Num(d.time_to_accepted_push_s);
        st["refused_pushes"] = d.RefusedTotal();
        ordered_json by = ordered_json::object();
        for (int r = 0; r < game::kRefusalReasons; ++r) by[game::RefusalKey(r)] = d.refused[static_cast<size_t>(r)];
        st["refused"] = by;
        ordered_json words = ordered_json::array();
        for (int r = 0; r < game::kRefusalReasons; ++r)
          if (d.refused[static_cast<size_t>(r)] > 0)
            words.push_back(std::to_string(d.refused[static_cast<size_t>(r)]) + " x " + game::RefusalPlainWords(r));
        st["refused_words"] = words;
        st["ended"] = d.Ending();
        stops.push_back(st);
      }
      j["stops"] = stops;
    }
    list.push_back(j);
  }
  out["sessions"] = list;
  std::printf("%s\n", out.dump(2, ' ', true, nlohmann::ordered_json::error_handler_t::replace).c_str());
}

/// `sessions --csv`: one row per stop, for instructors (units in the column names); the
/// sessions without a debrief are named on stderr, not left out silently.
void PrintCsv(const std::vector<game::Session>& all) {
  CsvTable t;
  t.header = {"session", "operator", "started", "arena", "safety", "outcome", "stop", "t_s", "speed_mps",
              "hold_start_s", "time_to_release_s", "time_to_accepted_push_s", "refused_pushes"};
  for (int r = 0; r < game::kRefusalReasons; ++r) t.header.push_back(std::string("refused_") + game::RefusalKey(r));
  t.header.push_back("ended");
  auto num = [](double x) { return std::isfinite(x) ? Fixed(x, 3) : std::string(); };
  std::vector<std::string> missing;
  for (const game::Session& s : all) {
    if (!s.has_debrief) {
      missing.push_back(Id(s));
      continue;
    }
    for (const game::StopDebrief& d : s.debrief.stops) {
      std::vector<std::string> row = {T(Id(s)), T(s.info.operator_name), T(s.info.started), T(game::ArenaLabel(s.info)),
                                      T(game::ModesFlown(s.info)), T(s.outcome), d.letter, num(d.t_s), num(d.speed_mps),
                                      num(d.hold_start_s), num(d.time_to_release_s), num(d.time_to_accepted_push_s),
                                      std::to_string(d.RefusedTotal())};
      for (int r : d.refused) row.push_back(std::to_string(r));
      row.push_back(d.Ending());
      t.rows.push_back(row);
    }
  }
  std::fputs(CsvText(t).c_str(), stdout);
  if (!missing.empty()) {
    std::string ids;
    for (const std::string& id : missing) ids += (ids.empty() ? "" : ", ") + T(id);
    std::fprintf(stderr, "skystop sessions: %zu session%s without a debrief (%s): %s\n", missing.size(),
                 missing.size() == 1 ? "" : "s", kNoDebrief, ids.c_str());
  }
}

int Sessions(const SessionsOptions& o) {
  try {
    if (o.json && o.csv) throw InputError("--json and --csv: give one of them");
    const std::string root = o.root.empty() ? game::SessionsRoot() : o.root;
    const std::vector<game::Session> all = game::ListSessions(root, o.op);
    if (o.json) {
      PrintJson(root, all);
      return 0;
    }
    if (o.csv) {
      PrintCsv(all);
      return 0;
    }
    if (all.empty()) {
      std::printf("no sessions under %s%s\n", T(root).c_str(), o.op.empty() ? "" : T("/" + o.op).c_str());
      return 0;
    }
    std::printf("%-20s  %-19s  %-10s  %-16s  %-14s  %-22s  %7s  %5s  %4s  %6s  %s\n", "id", "date", "operator",
                "arena", "safety", "outcome", "time s", "stops", "hits", "score", "replay");
    double flight_s = 0;
    int hits = 0, stops = 0, ok = 0;
    for (const game::Session& s : all) {
      const std::string outcome = s.outcome + (s.info.aborted ? " (quit)" : "");
      std::printf("%-20s  %-19s  %-10s  %-16s  %-14s  %-22s  %7.2f  %5d  %4d  %6s  %s\n", T(Id(s)).c_str(),
                  T(s.info.started).c_str(), T(s.info.operator_name).c_str(), T(game::ArenaLabel(s.info)).c_str(),
                  T(game::ModesFlown(s.info)).c_str(), T(outcome).c_str(), s.time_s, s.stops, s.collided ? 1 : 0,
                  ScoreText(s.info.score).c_str(), T(s.dir).c_str());
      flight_s += s.time_s;
      hits += s.collided ? 1 : 0;
      stops += s.stops;
      ok += s.outcome == "success";
    }
    const double n = static_cast<double>(all.size());
    std::printf("\n%zu sessions, %d successful, %.1f min flown; collisions/session %.2f, interventions/min %.2f\n",
                all.size(), ok, flight_s / 60, hits / n, flight_s > 0 ? stops / (flight_s / 60) : 0.0);
    std::printf("replay one: skystop replay ID (the first column) or its directory (the last)\n");
    PrintTrend(all);
    PrintBests(all);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop sessions: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterReplay(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* sub = root.add_subcommand("replay", "Re-fly a recorded play session and check it gives the same summary");
  sub->add_option("session", o->dir, "session id or directory (both listed by `skystop sessions`)")->required();
  sub->add_option("--root", o->root, "sessions directory a session id is looked up in (default $XDG_DATA_HOME/skystop/sessions)");
  sub->add_option("--video", o->video, "render the replay offscreen to this MP4 file");
  AddVideoFlags(sub, &o->video_opts);
  sub->add_flag("--quiet", o->quiet, "no progress on stderr");
  sub->add_flag("--write-debrief", o->write_debrief,
                "a session recorded before debriefs: write its debrief.json and debrief.png from this replay");
  AddSetOption(sub, &o->sets, &o->faults);
  sub->footer("Example: skystop replay 20261216-101500-1\n"
              "         skystop replay ~/.local/share/skystop/sessions/player/20261216-101500-1\n"
              "         (--set replays the same sticks with a parameter changed: a what-if; it diverges)");
  commands->push_back({sub, [o] { return Replay(*o); }});
}

void RegisterSessions(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<SessionsOptions>();
  CLI::App* sub = root.add_subcommand("sessions", "List recorded play sessions with their scores, the trend per arena and mode, and personal bests");
  sub->add_option("--operator", o->op, "only this operator's sessions");
  sub->add_option("--root", o->root, "sessions directory (default $XDG_DATA_HOME/skystop/sessions)");
  sub->add_flag("--json", o->json, "every session as JSON, with each stop's debrief");
  sub->add_flag("--csv", o->csv, "one CSV row per stop (debriefs), units in the column names");
  sub->footer("Example: skystop sessions --operator ana\n"
              "         skystop sessions --csv > stops.csv");
  commands->push_back({sub, [o] { return Sessions(*o); }});
}

}  // namespace skystop::app
