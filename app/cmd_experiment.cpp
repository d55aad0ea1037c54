// `skystop experiment` and `skystop report` (interfaces.md section 5): many paired trials,
// in parallel, sharded across machines, with the paper's tables and plots.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/figures.h"
#include "app/io.h"
#include "app/report.h"
#include "app/sweep.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/trial.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

namespace skystop::app {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kTrialColumns = {
    "world", "pilot", "safety", "seed", "outcome", "collided", "time_s", "mean_speed_mps",
    "mean_obstacle_distance_m", "min_obstacle_distance_m", "stops_issued", "distance_flown_m",
    "max_speed_mps", "fallback_stops", "collision_object", "failure_mode", "intervention_time_s",
    "controlled_mean_speed_mps"};
const std::vector<std::string> kStopColumns = {
    "world", "pilot", "safety", "seed", "t", "speed_mps", "obstacle_distance_m", "angle_deg",
    "c_stop", "kind", "plan_time_us", "candidates_tried", "x", "y", "z", "stop_s",
    "await_neutral_s", "recovery_s", "refused_s", "refusals", "held_s", "handed_back", "restop",
    "trigger", "since_handback_s", "trigger_x", "trigger_y", "trigger_z"};

struct Job {
  std::string world_arg;
  safety::Method mode;
  long long seed;
  bool keep_track;  ///< write tracks/ for this trial (the first trial of each cell)
  size_t point = 0;  ///< the sweep grid point (0 without a sweep)
  size_t world_index = 0;
  /// Names the job's progress files: world index, grid point, seed, mode.
  std::string Id() const {
    return "w" + std::to_string(world_index) + "-p" + std::to_string(point) + "-s" + std::to_string(seed) + "-" + MethodName(mode);
  }
};

struct Result {
  TrialSummary summary;
  std::string track_csv, queried_csv, circles, boxes;
  bool done = false;
};

/// Runs one trial, collecting the queried points when its track is kept.
void RunJob(const Job& job, const std::string& pilot, const Overrides& overrides, Result* res) {
  const TrialConfig cfg = MakeTrialConfig(job.world_arg, pilot, job.mode, job.seed, 0, overrides);
  Trial trial(cfg, WallMicros);
  std::set<std::tuple<int, int, int>> queried;
  std::ostringstream q;
  q << "x,y,z\n";
  long step = 0;
  while (!trial.Done()) {
    trial.Step();
    if (job.keep_track && ++step % 25 == 0) {
      for (const Eigen::Vector3d& p : trial.supervisor().diagnostics().queried_W) {
        if (p.z() < kFloorPointMaxZ) continue;  // the floor: every step queries it; it hides the rest
        const auto key = std::make_tuple(int(std::floor(p.x() * 10)), int(std::floor(p.y() * 10)),
                                         int(std::floor(p.z() * 10)));
        if (queried.insert(key).second) q << Fixed(p.x(), 2) << "," << Fixed(p.y(), 2) << "," << Fixed(p.z(), 2) << "\n";
      }
    }
  }
  res->summary = trial.Summary();
  if (job.keep_track) {
    std::ostringstream t;
    WriteTrajectoryCsv(trial.Trajectory(), t);
    res->track_csv = t.str();
    res->queried_csv = q.str();
    ObstacleOutlines(cfg.world, &res->circles, &res->boxes);
  }
  res->done = true;
}

std::vector<std::string> TrialRow(const TrialSummary& s) {
  int fallback = 0;
  for (const StopEvent& e : s.stops) fallback += e.record.kind == "fallback";
  return {s.world, s.pilot, s.safety, std::to_string(s.seed), s.outcome,
          s.collided ? "true" : "false", Fixed(s.time_s, 3), Fixed(s.mean_speed_mps), Fixed(s.mean_obstacle_distance_m),
          Fixed(s.min_obstacle_distance_m), std::to_string(s.stops.size()), Fixed(s.distance_flown_m, 3),
          Fixed(s.max_speed_mps), std::to_string(fallback), s.collided ? s.collision.object : "",
          s.failure_mode, Fixed(s.intervention_time_s, 3), Fixed(s.controlled_mean_speed_mps)};
}

/// The sweep grid: every combination of the axes' values (the last axis fastest), each as
/// the overrides it adds to the --set ones.
std::vector<Overrides> SweepGrid(const std::vector<SweepAxis>& axes) {
  std::vector<Overrides> grid(1);
  for (const SweepAxis& a : axes) {
    std::vector<Overrides> next;
    for (const Overrides& g : grid)
      for (const std::string& v : a.values) {
        Overrides p = g;
        p.push_back(ParseOverrides({a.name + "=" + v}, "--sweep", true).front());
        next.push_back(p);
      }
    grid = next;
  }
  return grid;
}

/// Parses `--sweep SECTION.KEY=V1,V2,...` (each value checked like --set; list-valued keys
/// cannot be swept); an axis given twice or also under --set is refused.
/// `fault_args`: `--fault-sweep NAME=V1,V2,...`, axes named "fault.NAME".
std::vector<SweepAxis> ParseSweeps(const std::vector<std::string>& param_args,
                                   const std::vector<std::string>& fault_args, const Overrides& sets) {
  std::vector<SweepAxis> axes;
  size_t points = 1;
  std::vector<std::pair<std::string, bool>> args;
  for (const std::string& a : param_args) args.emplace_back(a, false);
  for (const std::string& a : fault_args) args.emplace_back(a, true);
  for (const auto& [a, is_fault] : args) {
    const char* flag = is_fault ? "--fault-sweep" : "--sweep";
    const size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= a.size())
      throw InputError(std::string(flag) + " " + a +
                       (is_fault ? ": expected NAME=V1,V2,... (e.g. sensor.dropout=0,0.2,0.5,0.8)"
                                 : ": expected SECTION.KEY=V1,V2,... (e.g. safety.beta=0.2,0.3,0.4)"));
    SweepAxis axis;
    axis.name = (is_fault ? "fault." : "") + a.substr(0, eq);
    for (const std::string& v : SplitList(a.substr(eq + 1))) {
      if (!is_fault && axis.name.rfind("fault.", 0) == 0)
        throw InputError("--sweep " + a + ": faults are swept with --fault-sweep NAME=V1,V2,...");
      const Override o = ParseOverrides({axis.name + "=" + v}, flag, is_fault).front();
      if (v.find('[') != std::string::npos)
        throw InputError(std::string(flag) + " " + a + ": a list-valued parameter cannot be swept");
      if (std::find(axis.values.begin(), axis.values.end(), o.value) != axis.values.end())
        throw InputError(std::string(flag) + " " + a + ": the value " + o.value + " is listed twice");
      axis.values.push_back(o.value);
      axis.name = o.Name();
    }
    if (axis.values.empty()) throw InputError(std::string(flag) + " " + a + ": expected at least one value");
    for (const SweepAxis& b : axes)
      if (b.name == axis.name) throw InputError(std::string(flag) + " " + a + ": " + axis.name + " is swept twice");
    for (const Override& s : sets)
      if (s.Name() == axis.name)
        throw InputError(std::string(flag) + " " + a + ": " + axis.name + " is also given with " +
                         (is_fault ? "--fault" : "--set"));
    points *= axis.values.size();
    if (points > 1000) throw InputError("--sweep: the grid has more than 1000 points");
    axes.push_back(axis);
  }
  return axes;
}

/// Writes one finished trial: its tracks (the first trial of a cell), its stop rows, then
/// its trial row (last: its presence marks the trial done for --resume).
void WriteJobProgress(const Job& job, const Result& res, const std::vector<std::string>& point,
                      const std::vector<std::string>& trial_header, const std::vector<std::string>& stop_header,
                      const std::string& out, const std::string& done_file) {
  const TrialSummary& s = res.summary;
  if (job.keep_track) {
    const std::string base = out + "/tracks/" + s.world + "-" + std::to_string(s.seed);
    WriteFileAtomic(base + "-" + s.safety + "-traj.csv", res.track_csv);
    WriteFileAtomic(base + "-" + s.safety + "-queried.csv", res.queried_csv);
    WriteFileAtomic(base + "-circles.dat", res.circles);
    WriteFileAtomic(base + "-boxes.dat", res.boxes);
  }
  CsvTable trials{trial_header, {}, {}}, stops{stop_header, {}, {}};
  trials.rows.push_back(TrialRow(s));
  trials.rows.back().insert(trials.rows.back().end(), point.begin(), point.end());
  for (const StopEvent& e : s.stops) {
    const safety::StopRecord& r = e.record;
    stops.rows.push_back({s.world, s.pilot, s.safety, std::to_string(s.seed), Fixed(r.t, 3),
                          Fixed(r.speed_mps), Fixed(r.obstacle_distance_m), Fixed(r.angle_deg, 2), Fixed(r.c_stop),
                          r.kind, std::to_string(e.plan_time_us), std::to_string(r.candidates_tried),
                          Fixed(r.p_W.x(), 3), Fixed(r.p_W.y(), 3), Fixed(r.p_W.z(), 3),
                          Fixed(e.cost.stop_s, 3), Fixed(e.cost.await_neutral_s, 3),
                          Fixed(e.cost.recovery_s, 3), Fixed(e.cost.refused_s, 3),
                          std::to_string(e.cost.refusals), Fixed(e.cost.HeldS(), 3),
                          std::isfinite(e.cost.handback_t) ? "true" : "false",
                          e.cost.restop ? "true" : "false", r.trigger,
                          Fixed(e.cost.since_handback_s, 3), Fixed(r.trigger_W.x(), 3),
                          Fixed(r.trigger_W.y(), 3), Fixed(r.trigger_W.z(), 3)});
    stops.rows.back().insert(stops.rows.back().end(), point.begin(), point.end());
  }
  WriteFileAtomic(done_file.substr(0, done_file.size() - 10) + ".stops.csv", CsvText(stops));
  WriteFileAtomic(done_file, CsvText(trials));
}

struct ExperimentOptions {
  std::string worlds = "forest,warehouse", safety = "off,on", pilot = "operator", shard, out;
  std::vector<std::string> sets, faults, sweeps, fault_sweeps;
  int trials = 10;
  long long seed = 1;
  int jobs = 0;
  bool quiet = false;
  bool force = false;
  bool resume = false;
};

/// What an experiment flies: its description, the sweep grid (each point's overrides with the
/// --set ones) and every trial of this shard. Validates everything (every grid point's
/// parameters load for every world) before any work or any file; InputError otherwise.
struct Plan {
  ExperimentMeta meta;
  std::vector<Overrides> grid, point_overrides;
  std::vector<std::vector<std::string>> points;  ///< each grid point's values (GridPoints)
  std::vector<Job> work;
};

Plan PlanExperiment(const ExperimentOptions& o, const std::string& command) {
  Plan plan;
  ExperimentMeta& meta = plan.meta;
  // Validate everything before any work or any file.
  if (o.trials < 1) throw InputError("--trials: expected at least 1, got " + std::to_string(o.trials));
  if (o.out.empty()) throw InputError("--out: required");
  const Shard shard = ParseShard(o.shard, "--shard");
  const int shard_i = shard.index, shard_n = shard.count;
  const std::vector<std::string> modes = ParseModes(o.safety, "--safety");
  const std::vector<std::string> worlds = SplitList(o.worlds);
  if (worlds.empty()) throw InputError("--worlds: expected a comma-separated list of worlds");
  meta.worlds = worlds;
  meta.modes = modes;
  meta.pilot = o.pilot;
  meta.seed = o.seed;
  meta.trials = o.trials;
  meta.shards = {shard.Text()};
  meta.command = command;
  const Overrides sets = ParseSetsAndFaults(o.sets, o.faults);
  for (const Override& v : sets) meta.overrides.push_back(v.Text());
  meta.sweep = ParseSweeps(o.sweeps, o.fault_sweeps, sets);
  plan.grid = SweepGrid(meta.sweep);
  const std::vector<Overrides>& grid = plan.grid;
  if (static_cast<long long>(grid.size()) * o.trials * static_cast<long long>(worlds.size() * modes.size()) > 10000000)
    throw InputError("--sweep/--trials: more than 10,000,000 trials in all");
  for (const Overrides& g : grid) {
    Overrides all = sets;
    all.insert(all.end(), g.begin(), g.end());
    plan.point_overrides.push_back(all);
  }
  for (const std::string& w : worlds) {
    // Every grid point's parameters load (cross-field checks too) before any work.
    for (const Overrides& p : plan.point_overrides) {
      const TrialConfig c = MakeTrialConfig(w, o.pilot, safety::Method::kOn, o.seed, 0, p);
      Trial check(c);
    }
    const TrialConfig cfg = MakeTrialConfig(w, o.pilot, safety::Method::kOn, o.seed, 0, plan.point_overrides[0]);
    Trial probe(cfg);  // loads the pilot too
    if (std::find(meta.world_names.begin(), meta.world_names.end(), cfg.world.name) != meta.world_names.end())
      throw InputError("--worlds: two worlds are both named '" + cfg.world.name + "'");
    meta.world_names.push_back(cfg.world.name);
  }
  meta.jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // A mode flies a grid point only where a key it reads takes a new value (sweep.h): `off`
  // under a safety.* sweep flies each seed once, at the first point.
  plan.points = GridPoints(meta.sweep);
  std::map<std::string, std::vector<bool>> flown;
  for (const std::string& m : modes) flown[m] = FlownPoints(m, meta.sweep, plan.points);
  for (size_t wi = 0; wi < worlds.size(); ++wi)
    for (size_t g = 0; g < grid.size(); ++g)
      for (int i = 0; i < o.trials; ++i) {
        if (i % shard_n != shard_i) continue;
        for (const std::string& m : modes)
          if (flown[m][g])
            plan.work.push_back({worlds[wi], ParseMode(m, "--safety"), o.seed + i, i == shard_i && g == 0, g, wi});
      }
  return plan;
}

/// A table's columns with one more per swept parameter (named after it).
std::vector<std::string> WithAxes(std::vector<std::string> columns, const ExperimentMeta& meta) {
  for (const SweepAxis& a : meta.sweep) columns.push_back(a.name);
  return columns;
}

/// The tables of a finished experiment, assembled from each trial's progress files (so an
/// interrupted and resumed run gives the same files as one that was not), written to out.
void AssembleTables(const ExperimentMeta& meta, const std::vector<Job>& work,
                    const std::vector<std::string>& trial_header, const std::vector<std::string>& stop_header,
                    const std::function<std::string(const Job&)>& done_file, const std::string& out) {
  CsvTable trials{trial_header, {}, {}}, stops{stop_header, {}, {}};
  for (const Job& j : work) {
    const std::string f = done_file(j);
    const CsvTable t = ReadCsv(f);
    const CsvTable st = ReadCsv(f.substr(0, f.size() - 10) + ".stops.csv");
    if (t.header != trial_header || st.header != stop_header || t.rows.size() != 1)
      throw InputError(f + ": not a trial of this experiment (resume with the same command, or --force)");
    trials.rows.push_back(t.rows[0]);
    stops.rows.insert(stops.rows.end(), st.rows.begin(), st.rows.end());
  }
  // Trials kept by an interrupted run of an earlier build hold every swept cell: the same form
  // as the rest (sweep.h).
  CollapseUnreadAxes(meta, &trials);
  CollapseUnreadAxes(meta, &stops);
  SortRows(meta, &trials, &stops);
  WriteFileAtomic(out + "/trials.csv", CsvText(trials));
  WriteFileAtomic(out + "/stops.csv", CsvText(stops));
  WriteFileAtomic(out + "/experiment.json", MetaJson(meta));
}

/// `resume_key`: the command without the flags that may differ on a resume (--resume,
/// --force, --jobs, --quiet).
int Experiment(const ExperimentOptions& o, const std::string& command, const std::string& resume_key) {
  try {
    const Plan plan = PlanExperiment(o, command);
    ExperimentMeta meta = plan.meta;
    const std::vector<Overrides>& point_overrides = plan.point_overrides;
    const std::vector<Job>& work = plan.work;
    const int jobs = meta.jobs;
    // Each finished trial's rows go to DIR/.progress/ at once (tracks to tracks/); the
    // tables are assembled from there, so an interrupted run can be finished by --resume
    // and gives the same files as one that was not interrupted.
    RunDir out;
    if (o.resume) {
      if (ResumeRunDir(o.out, "--out", "experiment", resume_key, &out)) {
        std::fprintf(stderr, "skystop experiment: %s is complete; nothing to resume\n", o.out.c_str());
        return 0;
      }
    } else {
      out = PrepareRunDir(o.out, "--out", o.force, "experiment", command, resume_key, /*resumable=*/true);
    }
    const std::string progress = out.work() + "/.progress";
    auto done_file = [&](const Job& j) { return progress + "/" + j.Id() + ".trial.csv"; };
    size_t kept = 0;
    if (o.resume)
      for (const Job& j : work) kept += fs::exists(done_file(j));
    fs::create_directories(progress);
    fs::create_directories(out.work() + "/tracks");
    std::vector<size_t> todo;
    for (size_t k = 0; k < work.size(); ++k)
      if (!o.resume || !fs::exists(done_file(work[k]))) todo.push_back(k);
    if (o.resume && !o.quiet)
      std::fprintf(stderr, "skystop experiment: resuming %s: %zu of %zu trials kept, %zu to fly\n", o.out.c_str(),
                   kept, work.size(), todo.size());

    const std::vector<std::string> trial_header = WithAxes(kTrialColumns, meta);
    const std::vector<std::string> stop_header = WithAxes(kStopColumns, meta);
    std::atomic<int> success{0}, finished{0};
    const long t0 = WallMicros();
    auto status = [&] {
      const int d = finished;
      char b[64];
      std::snprintf(b, sizeof b, "%.0f %% success so far", d ? 100.0 * success / d : 0.0);
      return std::string(b);
    };
    // For tests: a real SIGINT, raised on ourselves after this many trials (a deterministic
    // Ctrl-C, where a timer would race the machine's speed).
    const char* stop_after = std::getenv("SKYSTOP_TEST_SIGINT_AFTER_TRIALS");
    const int sigint_after = stop_after ? std::atoi(stop_after) : -1;
    try {
    RunParallel(todo.size(), jobs, [&](size_t q) {
      const Job& job = work[todo[q]];
      Result res;
      RunJob(job, o.pilot, point_overrides[job.point], &res);
      const std::vector<std::string> point = PointCells(MethodName(job.mode), meta.sweep, plan.points[job.point]);
      WriteJobProgress(job, res, point, trial_header, stop_header, out.work(), done_file(job));
      success += res.summary.outcome == "success";
      if (++finished == sigint_after) std::raise(SIGINT);
    }, o.quiet, status, t0, kept, work.size());
    } catch (const Interruption&) {
      throw Interruption(std::to_string(kept + finished) + " of " + std::to_string(work.size()) +
                         " trials are kept in " + progress + "; finish with the same command and --resume");
    }
    if (!o.quiet) FinishProgress(work.size(), work.size(), status(), t0);
    meta.wall_s = (WallMicros() - t0) * 1e-6;

    AssembleTables(meta, work, trial_header, stop_header, done_file, out.work());
    WriteReport(out.work(), meta);
    std::error_code ec;
    fs::remove_all(progress, ec);
    out.Commit();
    if (!o.quiet)
      std::fprintf(stderr, "skystop experiment: %zu trials in %.1f s; report in %s/report.md\n",
                   work.size(), meta.wall_s, o.out.c_str());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop experiment: %s\n", e.what());
    return 2;
  }
}

struct ReportOptions {
  std::vector<std::string> dirs;
  std::string out;
  bool force = false;
  std::vector<int> trials;  ///< --trial N: draw these trials (1-based)
};

/// A trial `report --trial N` must re-fly to draw it (its tracks were not kept).
struct Refly {
  Job job;
  std::string world_name;
};

/// The parts of one experiment, read, checked against each other and merged (nothing is
/// written): InputError naming the file, line and column of the first problem.
struct Parts {
  ExperimentMeta meta;
  CsvTable trials, stops;
  std::vector<std::pair<std::string, std::string>> tracks;  ///< source path, file name
};

/// A part after the first must be of the same experiment as the merged ones `p`.
void CheckSameExperiment(const std::string& d, const ExperimentMeta& m, const CsvTable& t, const CsvTable& s,
                         const std::string& first, const Parts& p) {
  if (m.pilot != p.meta.pilot || m.seed != p.meta.seed || m.trials != p.meta.trials)
    throw InputError(d + "/experiment.json: field 'pilot'/'seed'/'trials': expected the same as in " +
                     first + " (parts of one experiment)");
  if (m.overrides != p.meta.overrides)
    throw InputError(d + "/experiment.json: field 'overrides': expected the same --set as in " + first);
  if (m.sweep.size() != p.meta.sweep.size() ||
      !std::equal(m.sweep.begin(), m.sweep.end(), p.meta.sweep.begin(), [](const SweepAxis& a, const SweepAxis& b) {
        return a.name == b.name && a.values == b.values;
      }))
    throw InputError(d + "/experiment.json: field 'sweep': expected the same --sweep as in " + first);
  if (t.header != p.trials.header || s.header != p.stops.header)
    throw InputError(d + ": CSV columns differ from " + first);
}

/// Checks the track files of part `d` the figures read and lists them (source path, name).
void ReadTracks(const std::string& d, std::vector<std::pair<std::string, std::string>>* tracks) {
  if (fs::is_directory(d + "/tracks"))
    for (const auto& e : fs::directory_iterator(d + "/tracks")) {
      const std::string name = e.path().filename().string();
      if (name.find("-traj.csv") != std::string::npos) {
        const CsvTable tr = ReadCsv(e.path().string());
        ValidateCsv(tr, e.path().string(),
                    {{"t", CsvKind::kNumber}, {"x", CsvKind::kNumber}, {"y", CsvKind::kNumber},
                     {"safety_state", CsvKind::kText}, {"c_stop_min", CsvKind::kNumber},
                     {"c_stop_point_distance", CsvKind::kNumber},
                     {"c_stop_point_angle_deg", CsvKind::kNumber}});
        if (tr.Col("c_stop_point_z") >= 0)
          ValidateCsv(tr, e.path().string(), {{"c_stop_point_z", CsvKind::kNumber}});
      } else if (name.find("-queried.csv") != std::string::npos) {
        ValidateCsv(ReadCsv(e.path().string()), e.path().string(),
                    {{"x", CsvKind::kNumber}, {"y", CsvKind::kNumber}});
      }
      tracks->emplace_back(e.path().string(), name);
    }
}

Parts ReadParts(const std::vector<std::string>& dirs) {
  Parts p;
  ExperimentMeta& meta = p.meta;
  CsvTable &trials = p.trials, &stops = p.stops;
  std::vector<std::pair<std::string, std::string>>& tracks = p.tracks;
  std::set<std::string> keys;
  for (size_t i = 0; i < dirs.size(); ++i) {
    const std::string& d = dirs[i];
    CheckRunDirComplete(d, "experiment");
    const ExperimentMeta m = ReadMeta(d + "/experiment.json");
    const CsvTable t = ReadCsv(d + "/trials.csv");
    const CsvTable s = ReadCsv(d + "/stops.csv");
    ValidateCsv(t, d + "/trials.csv", TrialCsvColumns());
    ValidateCsv(s, d + "/stops.csv", StopCsvColumns());
    if (s.Col("stop_s") >= 0) ValidateCsv(s, d + "/stops.csv", StopCostCsvColumns());
    // Columns the figures read, where the file has them (older files lack some).
    for (const char* c : {"x", "y", "z", "trigger_x", "trigger_y", "trigger_z"})
      if (s.Col(c) >= 0) ValidateCsv(s, d + "/stops.csv", {{c, CsvKind::kNumber}});
    for (const char* c : {"collision_object"})
      if (t.Col(c) >= 0) ValidateCsv(t, d + "/trials.csv", {{c, CsvKind::kText}});
    if (i == 0) {
      meta = m;
      meta.shards.clear();
      meta.wall_s = 0;
      trials.header = t.header;
      stops.header = s.header;
    } else {
      CheckSameExperiment(d, m, t, s, dirs[0], p);
      for (const auto& w : m.world_names)
        if (std::find(meta.world_names.begin(), meta.world_names.end(), w) == meta.world_names.end())
          meta.world_names.push_back(w);
      for (const auto& md : m.modes)
        if (std::find(meta.modes.begin(), meta.modes.end(), md) == meta.modes.end()) meta.modes.push_back(md);
    }
    meta.shards.insert(meta.shards.end(), m.shards.begin(), m.shards.end());
    meta.wall_s += m.wall_s;
    const int cw = t.Col("world"), cs = t.Col("safety"), cd = t.Col("seed");
    if (cw < 0 || cs < 0 || cd < 0) throw InputError(d + "/trials.csv: missing world, safety or seed columns");
    // A sweep's trials are told apart by their grid point too (one column per axis; empty
    // where the mode does not read the key). A directory written before such a mode was
    // flown once holds a copy per grid point: only the first is kept (sweep.h).
    ValidateSweepCells(t, d + "/trials.csv", m);
    ValidateSweepCells(s, d + "/stops.csv", m);
    CsvTable part = t, part_stops = s;
    CollapseUnreadAxes(m, &part);
    CollapseUnreadAxes(m, &part_stops);
    ValidatePart(d, m, part, part_stops);
    for (const auto& r : part.rows) {
      std::string key = r[cw] + "/" + r[cs] + "/" + r[cd];
      const std::vector<std::string> cells = AxisCells(part, m.sweep, r);
      for (size_t ai = 0; ai < cells.size(); ++ai) key += "/" + m.sweep[ai].name + "=" + cells[ai];
      if (!keys.insert(key).second)
        throw InputError(d + "/trials.csv: trial " + key + " appears in two parts");
      trials.rows.push_back(r);
    }
    stops.rows.insert(stops.rows.end(), part_stops.rows.begin(), part_stops.rows.end());
    ReadTracks(d, &tracks);
  }
  return p;
}

/// `report --trial N`: the seeds to draw (into `draw`), and the trials among them to fly
/// again (their tracks were not kept; every trial is deterministic, so the recorded worlds,
/// pilot, seed and parameters fly it again). Checks that each still loads (InputError).
std::vector<Refly> PlanReflies(const std::vector<int>& trial_numbers, const ExperimentMeta& meta,
                               const std::vector<std::pair<std::string, std::string>>& tracks,
                               std::vector<long long>* draw) {
  std::vector<Refly> refly;
  for (int n : trial_numbers) {
    if (n < 1 || n > meta.trials)
      throw InputError("--trial: expected a trial in [1, " + std::to_string(meta.trials) + "], got " +
                       std::to_string(n));
    const long long seed = meta.seed + n - 1;
    if (std::find(draw->begin(), draw->end(), seed) != draw->end()) continue;
    draw->push_back(seed);
    if (meta.worlds.size() != meta.world_names.size())
      throw InputError("--trial: the parts fly different worlds; draw a trial from one part");
    for (size_t wi = 0; wi < meta.worlds.size(); ++wi)
      for (const std::string& mode : meta.modes) {
        const std::string name = meta.world_names[wi] + "-" + std::to_string(seed) + "-" + mode + "-traj.csv";
        if (std::any_of(tracks.begin(), tracks.end(), [&](const auto& t) { return t.second == name; })) continue;
        Refly r{{meta.worlds[wi], ParseMode(mode, "experiment.json: field 'modes'"), seed, true, 0, wi}, meta.world_names[wi]};
        // The world and pilot must still load (their files may have moved since).
        try {
          MakeTrialConfig(r.job.world_arg, meta.pilot, safety::Method::kOn, seed, 0, FlownOverrides(meta));
        } catch (const InputError& e) {
          throw InputError(std::string("--trial ") + std::to_string(n) + ": cannot fly it again to draw it: " + e.what());
        }
        refly.push_back(r);
      }
  }
  return refly;
}

/// Flies the planned trials again into out/tracks/, warning for each that flies differently
/// from its row of trials.csv (the binary or the assets changed since the experiment).
void FlyAgain(const std::vector<Refly>& refly, const ExperimentMeta& meta, const CsvTable& trials,
              const std::string& out) {
  if (refly.empty()) return;
  const Overrides flown = FlownOverrides(meta);
  std::vector<Result> results(refly.size());
  RunParallel(refly.size(), std::max(1u, std::thread::hardware_concurrency()),
              [&](size_t i) { RunJob(refly[i].job, meta.pilot, flown, &results[i]); }, true,
              [] { return std::string(); }, WallMicros());
  for (size_t i = 0; i < refly.size(); ++i) {
    const TrialSummary& s = results[i].summary;
    const std::string base = out + "/tracks/" + refly[i].world_name + "-" + std::to_string(s.seed);
    WriteFileAtomic(base + "-" + s.safety + "-traj.csv", results[i].track_csv);
    WriteFileAtomic(base + "-" + s.safety + "-queried.csv", results[i].queried_csv);
    WriteFileAtomic(base + "-circles.dat", results[i].circles);
    WriteFileAtomic(base + "-boxes.dat", results[i].boxes);
    // The same trial as trials.csv's row, unless the build or the assets changed since.
    const std::vector<std::string> row = TrialRow(s);
    const int cw = trials.Col("world"), cs = trials.Col("safety"), cd = trials.Col("seed");
    bool same = false;
    for (const auto& r : trials.rows) {
      if (r[cw] != refly[i].world_name || r[cs] != s.safety || r[cd] != std::to_string(s.seed)) continue;
      bool first_point = true;
      const std::vector<std::string> cells = AxisCells(trials, meta.sweep, r);
      for (size_t ai = 0; ai < cells.size(); ++ai)  // empty: one trial for every value
        first_point = first_point && (cells[ai].empty() || cells[ai] == meta.sweep[ai].values.front());
      if (!first_point) continue;
      same = true;
      for (size_t c = 0; c < row.size() && c < kTrialColumns.size(); ++c) {
        const int k = trials.Col(kTrialColumns[c]);
        same = same && (k < 0 || r[k] == row[c]);
      }
    }
    if (!same)
      std::fprintf(stderr,
                   "skystop report: warning: %s seed %lld under %s, flown again to draw it, differs from "
                   "trials.csv (the binary or the assets changed since the experiment); the figure shows "
                   "the trial as flown now\n",
                   refly[i].world_name.c_str(), static_cast<long long>(s.seed), s.safety.c_str());
  }
}

int Report(const ReportOptions& o, const std::string& command) {
  try {
    if (o.dirs.empty()) throw InputError("expected at least one experiment directory");
    // Read and check every part before writing anything, each under its read lock (held to
    // the end: the tracks are copied from it last), so that no part changes runs meanwhile.
    std::vector<std::unique_ptr<ReadLock>> reading;
    for (const std::string& d : o.dirs) reading.push_back(std::make_unique<ReadLock>(d));
    Parts parts = ReadParts(o.dirs);
    ExperimentMeta& meta = parts.meta;
    CsvTable &trials = parts.trials, &stops = parts.stops;
    const auto& tracks = parts.tracks;
    if (o.out.empty()) throw InputError("--out: required");
    bool in_place = false;
    for (const std::string& d : o.dirs)
    {
      std::error_code ec;
      in_place = in_place || fs::equivalent(d, o.out, ec);
    }
    std::vector<long long> draw;
    const std::vector<Refly> refly = PlanReflies(o.trials, meta, tracks, &draw);
    if (o.force) RefuseOutOverParts(o.out, o.dirs, "--out");  // before anything is removed
    for (const auto& track : tracks) RequireRegularFile(track.first, "tracks/");  // before anything is written
    RunDir out = in_place ? InPlaceRunDir(o.out, "--out", "experiment", command)  // a part's report, where it is
                          : PrepareRunDir(o.out, "--out", o.force, "experiment", command);
    SortRows(meta, &trials, &stops);
    fs::create_directories(out.work() + "/tracks");
    for (const auto& [src, name] : tracks) {
      const std::string dst = out.work() + "/tracks/" + name;
      if (fs::absolute(src) != fs::absolute(dst)) CopyRegularFile(src, dst);  // never through a link
    }
    try {
      FlyAgain(refly, meta, trials, out.work());
    } catch (const Interruption& e) {
      throw Interruption(std::string(e.what()) + "; " + out.KeptNote());
    }
    WriteFileAtomic(out.work() + "/trials.csv", CsvText(trials));
    WriteFileAtomic(out.work() + "/stops.csv", CsvText(stops));
    WriteFileAtomic(out.work() + "/experiment.json", MetaJson(meta));
    WriteReport(out.work(), meta, draw);
    out.Commit();
    std::fprintf(stderr, "skystop report: %zu trials from %zu parts; report in %s/report.md\n",
                 trials.rows.size(), o.dirs.size(), o.out.c_str());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop report: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterExperiment(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<ExperimentOptions>();
  CLI::App* sub = root.add_subcommand("experiment", "Fly many paired trials and write the paper's tables");
  sub->add_option("--worlds", o->worlds, "comma-separated built-in worlds or world files")->capture_default_str();
  sub->add_option("--trials", o->trials, "trials per world and safety mode")->check(IntRangeCheck(1, 100000))->capture_default_str();
  sub->add_option("--safety", o->safety, "comma-separated modes (off, on, brake, limiter) or all")->capture_default_str();
  sub->add_option("--pilot", o->pilot, "built-in pilot or pilot file")->capture_default_str();
  sub->add_option("--seed", o->seed, "base seed: trial i flies seed BASE + i")->check(SeedCheck())->capture_default_str();
  sub->add_option("--jobs", o->jobs, "parallel trials, 1..256 (default: the number of cores)")->check(IntRangeCheck(1, 256));
  sub->add_option("--shard", o->shard, "I/N: run only trials i with i mod N == I");
  sub->add_option("--out", o->out, "output directory")->required();
  sub->add_flag("--quiet", o->quiet, "no progress bar");
  sub->add_flag("--force", o->force, "--out may hold an earlier run: empty it first");
  sub->add_flag("--resume", o->resume,
                "finish an interrupted run in --out (the same command): fly only the trials it lacks");
  AddSetOption(sub, &o->sets, &o->faults);
  sub->add_option("--sweep", o->sweeps,
                  "SECTION.KEY=V1,V2,...: fly the same paired seeds at every value (repeatable: the "
                  "cartesian product); trials.csv gains a column per swept key")
      ->allow_extra_args(false);
  sub->add_option("--fault-sweep", o->fault_sweeps,
                  "NAME=V1,V2,...: fly the same paired seeds at every level of a fault (repeatable, "
                  "combines with --sweep); the report plots success, collisions and stops against it")
      ->allow_extra_args(false);
  sub->footer("Examples:\n"
              "  skystop experiment --out runs/paper                       (the paper's protocol)\n"
              "  skystop experiment --worlds forest --trials 50 --safety off,on,brake --seed 1000 --out runs/f\n"
              "  skystop experiment --worlds forest --safety on --trials 20 \\\n"
              "      --sweep safety.beta=0.2,0.3,0.4 --sweep safety.w3=0.8,1.2 --out runs/sweep\n"
              "  skystop experiment --safety off,on,brake --trials 20 --fault-sweep sensor.dropout=0,0.2,0.5,0.8 --out runs/dropout");
  commands->push_back({sub, [o, sub] {
                         if (o->resume && o->force) {
                           std::fprintf(stderr, "skystop experiment: --resume and --force: choose one\n");
                           return 2;
                         }
                         return Experiment(*o, CommandLine(sub),
                                           CommandLine(sub, {"--resume", "--force", "--jobs", "--quiet"}));
                       }});
  auto r = std::make_shared<ReportOptions>();
  CLI::App* rep = root.add_subcommand("report", "Merge experiment (shard) directories and regenerate the report");
  rep->add_option("dirs", r->dirs, "experiment directories")->required();
  rep->add_option("--out", r->out, "output directory (one of the parts: regenerate its report there)")->required();
  rep->add_flag("--force", r->force, "--out may hold an earlier run: empty it first");
  rep->add_option("--trial", r->trials,
                  "draw trial N's track and C_stop figures (repeatable; 1-based; flown again when its tracks "
                  "were not kept)")
      ->check(IntRangeCheck(1, 100000));
  rep->footer("Examples:\n"
              "  skystop report runs/s0 runs/s1 --out runs/merged\n"
              "  skystop report runs/paper --out runs/paper --trial 4     (draw trial 4 too)");
  commands->push_back({rep, [r, rep] { return Report(*r, CommandLine(rep)); }});
}

}  // namespace skystop::app
