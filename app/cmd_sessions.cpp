// `skystop replay SESSION_DIR` (re-fly a recorded flight, compare its summary, optionally
// render it) and `skystop sessions` (the training log: every flight, the trend, best times).
#include "app/campaign.h"
#include "app/commands.h"
#include "app/game/session.h"
#include "app/video_capture.h"
#include "engine/errors.h"
#include "engine/param_table.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

namespace skystop::app {
namespace {

struct ReplayOptions {
  std::string dir, video, camera = "follow", size = "1280x720";
  double fps = 30;
  bool quiet = false;
  std::vector<std::string> sets, faults;
};

int Replay(const ReplayOptions& o) {
  try {
    const Overrides extra = ParseSetsAndFaults(o.sets, o.faults);
    for (const Override& v : extra)
      if (v.section == "operator") throw InputError("--set " + v.Text() + ": operator.* does not apply to a replay (the pilot is the recording)");
    const game::Session s = game::LoadSession(o.dir, true);
    // The engine's files may have changed since the recording: say so before re-flying.
    const game::SessionInfo now =
        game::DescribeTrial(TrialConfig{}, s.info.world, s.info.operator_name, s.info.max_speed);
    for (const auto& a : s.info.assets)
      for (const auto& b : now.assets)
        if (a.first == b.first && a.second != b.second)
          std::fprintf(stderr, "skystop replay: note: assets/%s changed since the recording\n", a.first.c_str());
    std::unique_ptr<VideoCapture> video;
    auto on_step = [&](const Trial& t) {
      if (o.video.empty()) return;
      if (!video) {
        VideoOptions vo;
        vo.mp4 = o.video;
        vo.size = o.size;
        vo.fps = o.fps;
        vo.camera = o.camera;
        vo.progress = !o.quiet;
        video = std::make_unique<VideoCapture>(vo, t);
      }
      video->Frame(t);
    };
    const std::unique_ptr<Trial> trial = game::ReplaySession(s, on_step, extra);
    if (video) video->Finish();
    const TrialSummary& r = trial->Summary();
    std::printf("replayed %s: %s, %s, safety %s, seed %llu: %s in %.2f s, %zu stops\n", o.dir.c_str(),
                s.info.operator_name.c_str(), r.world.c_str(), r.safety.c_str(),
                static_cast<unsigned long long>(r.seed), r.outcome.c_str(), r.time_s, r.stops.size());
    const std::string diff = game::CompareSummaries(s.summary_json, SummaryJson(r, 2));
    if (diff.empty()) {
      std::printf("replay matches\n");
    } else {
      std::printf("replay diverged\n");
      std::fprintf(stderr, "replay DIVERGED: %s\n", diff.c_str());
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop replay: %s\n", e.what());
    return 2;
  }
}

struct SessionsOptions {
  std::string op, root;
};

int Sessions(const SessionsOptions& o) {
  try {
    const std::string root = o.root.empty() ? game::SessionsRoot() : o.root;
    const std::vector<game::Session> all = game::ListSessions(root, o.op);
    if (all.empty()) {
      std::printf("no sessions under %s%s\n", root.c_str(), o.op.empty() ? "" : ("/" + o.op).c_str());
      return 0;
    }
    std::printf("%-19s  %-10s  %-12s  %-7s  %-24s  %7s  %5s  %4s\n", "date", "operator", "world", "safety",
                "outcome", "time s", "stops", "hits");
    double flight_s = 0, best = INFINITY;
    int hits = 0, stops = 0, ok = 0;
    struct Best {
      double t = INFINITY;
      std::string who, when, safety;
    };
    std::map<std::string, Best> best_by_arena;
    for (const game::Session& s : all) {
      const std::string outcome = s.outcome + (s.info.aborted ? " (ended)" : "");
      // A thinned or thickened forest is another arena as far as times go.
      char dens[24] = "";
      if (s.info.forest_density != 1.0) std::snprintf(dens, sizeof dens, " x%.2f", s.info.forest_density);
      const std::string arena = s.info.world_name + dens;
      std::printf("%-19s  %-10s  %-12s  %-7s  %-24s  %7.2f  %5d  %4d\n", s.info.started.c_str(),
                  s.info.operator_name.c_str(), arena.c_str(), s.info.safety.c_str(), outcome.c_str(),
                  s.time_s, s.stops, s.collided ? 1 : 0);
      flight_s += s.time_s;
      hits += s.collided ? 1 : 0;
      stops += s.stops;
      if (s.outcome == "success") {
        ++ok;
        best = std::min(best, s.time_s);
        Best& b = best_by_arena[arena];
        if (s.time_s < b.t) b = {s.time_s, s.info.operator_name, s.info.started, s.info.safety};
      } else {
        best_by_arena.emplace(arena, Best{});
      }
    }
    const double n = static_cast<double>(all.size());
    std::printf("\n%zu sessions, %d successful, %.1f min flown\n", all.size(), ok, flight_s / 60);
    if (std::isfinite(best)) std::printf("best time            %.2f s\n", best);
    else std::printf("best time            -- (no successful flight yet)\n");
    std::printf("collisions/session   %.2f\n", hits / n);
    std::printf("interventions/min    %.2f\n", flight_s > 0 ? stops / (flight_s / 60) : 0.0);
    if (all.size() >= 4) {
      // Trend: the first half of the sessions against the second half.
      const size_t half = all.size() / 2;
      auto figures = [&](size_t a, size_t b, double* hit_rate, double* per_min) {
        double t = 0;
        int h = 0, st = 0;
        for (size_t i = a; i < b; ++i) {
          t += all[i].time_s;
          h += all[i].collided ? 1 : 0;
          st += all[i].stops;
        }
        *hit_rate = h / static_cast<double>(b - a);
        *per_min = t > 0 ? st / (t / 60) : 0;
      };
      double h1, p1, h2, p2;
      figures(0, half, &h1, &p1);
      figures(half, all.size(), &h2, &p2);
      std::printf("trend (first %zu vs last %zu): collisions/session %.2f -> %.2f, interventions/min %.2f -> %.2f\n",
                  half, all.size() - half, h1, h2, p1, p2);
    }
    std::printf("\nbest times per arena\n%-12s  %8s  %-10s  %-7s  %s\n", "arena", "time s", "operator", "safety", "date");
    for (const auto& [arena, b] : best_by_arena) {
      if (std::isfinite(b.t))
        std::printf("%-12s  %8.2f  %-10s  %-7s  %s\n", arena.c_str(), b.t, b.who.c_str(), b.safety.c_str(), b.when.c_str());
      else
        std::printf("%-12s  %8s  (no successful flight)\n", arena.c_str(), "--");
    }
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
  sub->add_option("session", o->dir, "session directory (see `skystop sessions`)")->required();
  sub->add_option("--video", o->video, "render the replay offscreen to this MP4 file");
  sub->add_option("--size,--video-size", o->size, "video size WxH")->capture_default_str();
  sub->add_option("--fps", o->fps, "video frames per second of sim time")->capture_default_str();
  sub->add_option("--camera", o->camera, "follow | fpv | top")->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "no progress on stderr");
  AddSetOption(sub, &o->sets, &o->faults);
  sub->footer("Example: skystop replay ~/.local/share/skystop/sessions/player/20261216-101500\n"
              "         (--set replays the same sticks with a parameter changed: a what-if; it diverges)");
  commands->push_back({sub, [o] { return Replay(*o); }});
}

void RegisterSessions(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<SessionsOptions>();
  CLI::App* sub = root.add_subcommand("sessions", "List recorded play sessions, the trend and best times");
  sub->add_option("--operator", o->op, "only this operator's sessions");
  sub->add_option("--root", o->root, "sessions directory (default $XDG_DATA_HOME/skystop/sessions)");
  sub->footer("Example: skystop sessions --operator ana");
  commands->push_back({sub, [o] { return Sessions(*o); }});
}

}  // namespace skystop::app
