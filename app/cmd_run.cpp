// `skystop run`: one headless trial (interfaces.md section 1).
#include "app/campaign.h"
#include "app/commands.h"
#include "app/io.h"
#include "app/video_capture.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/trial.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <unistd.h>

namespace skystop::app {
namespace {

struct RunOptions {
  std::string world, pilot = "operator", safety = "on", out, video, frames, map_out;
  VideoOptions video_opts;
  uint64_t seed = 0;
  double max_time = 0;
  std::vector<std::string> sets, faults;
  bool json = false;
  bool quiet = false;
  bool force = false;
  std::string command;
};

void PrintHuman(const TrialSummary& s) {
  std::printf("world %s, pilot %s, safety %s, seed %llu\n", s.world.c_str(), s.pilot.c_str(),
              s.safety.c_str(), static_cast<unsigned long long>(s.seed));
  // What flew differently from the shipped parameters: the --set and --fault in force.
  std::string sets, faults;
  for (const Override& v : s.overrides) {
    std::string& list = v.section == "fault" ? faults : sets;
    list += (list.empty() ? "" : ", ") + (v.section == "fault" ? v.key + "=" + v.value : v.Text());
  }
  std::printf("  overrides         %s\n", sets.empty() ? "none (the shipped parameters)" : sets.c_str());
  std::printf("  faults            %s\n", faults.empty() ? "none" : faults.c_str());
  std::printf("  outcome           %s", s.outcome.c_str());
  if (s.collided)
    std::printf(" (hit %s at t = %.2f s, [%.2f, %.2f, %.2f])", s.collision.object.c_str(),
                s.collision.t, s.collision.p_W.x(), s.collision.p_W.y(), s.collision.p_W.z());
  std::printf("\n  time              %.2f s\n", s.time_s);
  std::printf("  distance flown    %.2f m\n", s.distance_flown_m);
  std::printf("  speed             %.2f m/s mean, %.2f m/s max\n", s.mean_speed_mps, s.max_speed_mps);
  std::printf("  obstacle distance %.2f m mean, %.2f m min\n", s.mean_obstacle_distance_m,
              s.min_obstacle_distance_m);
  std::printf("  stops issued      %zu\n", s.stops.size());
  for (const StopEvent& e : s.stops)
    std::printf("    t %6.2f s  %-8s speed %.2f m/s  obstacle %.2f m at %5.1f deg  C_stop %.3f  "
                "candidates %d  plan %ld us\n",
                e.record.t, e.record.kind.c_str(), e.record.speed_mps, e.record.obstacle_distance_m,
                e.record.angle_deg, e.record.c_stop, e.record.candidates_tried, e.plan_time_us);
}

int Run(const RunOptions& o) {
  try {
    const safety::Method method = ParseMode(o.safety, "--safety");
    if (o.max_time < 0) throw InputError("--max-time: expected a positive number of seconds");
    const Overrides overrides = ParseSetsAndFaults(o.sets, o.faults);
    const TrialConfig cfg = MakeTrialConfig(o.world, o.pilot, method, o.seed, o.max_time, overrides);
    Trial trial(cfg, WallMicros);
    std::unique_ptr<VideoCapture> video;
    if (!o.video.empty() || !o.frames.empty()) {
      VideoOptions vo = o.video_opts;
      vo.mp4 = o.video;
      vo.frames_dir = o.frames;
      vo.progress = !o.quiet;
      video = std::make_unique<VideoCapture>(vo, trial);  // validates before any work
      if (vo.around_stops > 0) {  // fly it once to find its stops (it flies the same again)
        Trial first(cfg);
        while (!first.Done()) first.Step();
        video->AroundStops(first.Summary());
      }
    }
    RunDir out;
    if (!o.out.empty()) out = PrepareRunDir(o.out, "--out", o.force, "run", o.command);
    if (!o.map_out.empty()) {
      const std::string dir = o.map_out.find('/') == std::string::npos
                                  ? "." : o.map_out.substr(0, o.map_out.rfind('/') + 1);
      if (o.map_out.size() < 4 || o.map_out.substr(o.map_out.size() - 3) != ".bt")
        throw InputError("--map-out: expected an OctoMap file name ending in .bt, got '" + o.map_out + "'");
      if (access(dir.c_str(), W_OK) != 0)
        throw InputError("--map-out " + o.map_out + ": the directory is missing or not writable");
      if (const std::string bad = OutputTargetProblem(o.map_out); !bad.empty())
        throw InputError("--map-out " + o.map_out + ": " + bad);
    }
    if (video) video->Frame(trial);
    const std::string kept = o.out.empty() ? "nothing was written" : "no result was written; " + out.KeptNote();
    while (!trial.Done()) {
      trial.Step();
      if (video) video->Frame(trial);
      if (trial.t() >= 0 && (std::lround(trial.t() / trial.dt()) % 25) == 0) ThrowIfInterrupted(kept);
    }
    if (video) video->Finish();
    const TrialSummary& s = trial.Summary();
    if (!o.out.empty()) {
      WriteFileAtomic(out.work() + "/summary.json", SummaryJson(s, 2) + "\n");
      std::ostringstream csv;
      WriteTrajectoryCsv(trial.Trajectory(), csv);
      WriteFileAtomic(out.work() + "/trajectory.csv", csv.str());
      out.Commit();
    }
    if (!o.map_out.empty() && !trial.map().WriteTree(o.map_out))  // whole or not at all
      throw std::runtime_error("OctoMap cannot encode the map for " + o.map_out);
    if (o.json)
      std::printf("%s\n", SummaryJson(s).c_str());
    else
      PrintHuman(s);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop run: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterRun(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* sub = root.add_subcommand("run", "Fly one headless trial and print its summary");
  sub->add_option("--world", o->world, "built-in world (forest, warehouse, thicket) or a world file")->required();
  sub->add_option("--pilot", o->pilot, "built-in pilot (operator, trained, careful) or a pilot file")->capture_default_str();
  sub->add_option("--safety", o->safety, "off | on (the paper's method) | brake | limiter")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "seeds everything random in the trial")->check(SeedCheck())->capture_default_str();
  sub->add_option("--max-time", o->max_time, "time limit in seconds (default: the world's; at most an hour)")->check(MaxTimeCheck());
  sub->add_option("--out", o->out, "write DIR/summary.json and DIR/trajectory.csv");
  sub->add_flag("--json", o->json, "print the summary as one JSON object on stdout");
  sub->add_option("--map-out", o->map_out, "write the observed map as an OctoMap .bt file (octovis reads it)");
  sub->add_option("--video", o->video, "render the trial offscreen to this MP4 file");
  sub->add_option("--frames", o->frames, "render the trial to PNG frames in this directory");
  AddVideoFlags(sub, &o->video_opts);
  sub->add_flag("--quiet", o->quiet, "no progress on stderr");
  AddSetOption(sub, &o->sets, &o->faults);
  sub->add_flag("--force", o->force, "--out may hold an earlier run: empty it first");
  sub->footer("Example: skystop run --world forest --pilot operator --safety on --seed 3 --json\n"
              "         skystop run --world warehouse --pilot operator --set safety.beta=0.25 --out run1");
  commands->push_back({sub, [o, sub] {
                         o->command = CommandLine(sub);
                         return Run(*o);
                       }});
}

}  // namespace skystop::app
