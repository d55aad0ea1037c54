// `skystop falsify` (interfaces.md section 7): generates cases from seeded parametric
// families, flies each under every safety mode, searches near the worst ones, and reports
// the collisions the safety net let through. `--merge` joins shard directories.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/falsify/families.h"
#include "app/falsify/report.h"
#include "app/falsify/search.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/trial.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace skystop::app {
namespace fs = std::filesystem;
using namespace falsify;
namespace {

struct FalsifyOptions {
  std::string families = "all", modes = "off,on", shard, out;
  std::vector<std::string> merge;
  int trials = 200;
  long long seed = 1;
  int jobs = 0;
  bool jobs_given = false;
  bool quiet = false;
  bool record_off = false;  ///< also write failures/<case>-off/ for collisions with safety off
  int branches = 0;         ///< branches per run from its near-miss state (search.h: BranchRun)
  std::vector<std::string> sets, faults;
  bool force = false;
};

std::vector<std::string> ParseFamilies(const std::string& s) {
  const std::vector<std::string>& all = FamilyNames();
  std::string expected;
  for (const auto& f : all) expected += (expected.empty() ? "" : ", ") + f;
  if (s == "all") return all;
  const std::vector<std::string> given = SplitList(s);
  if (given.empty()) throw InputError("--families: expected all or a comma-separated list of " + expected);
  for (const std::string& f : given) {
    if (!IsFamily(f))
      throw InputError("--families: unknown family '" + f + "' (expected all or a comma-separated list of " + expected + ")");
    if (std::count(given.begin(), given.end(), f) > 1)
      throw InputError("--families: family '" + f + "' is listed twice");
  }
  std::vector<std::string> out;  // canonical order, whatever the order given
  for (const auto& f : all)
    if (std::find(given.begin(), given.end(), f) != given.end()) out.push_back(f);
  return out;
}

/// --out: its parent must exist; the directory itself is made.
void CheckOutParent(const std::string& out) {
  if (out.empty()) throw InputError("--out: required");
  fs::path parent = fs::path(out).lexically_normal().parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError("--out " + out + ": the parent directory " + parent.string() + " does not exist");
}

/// A private directory for the cases' files while they fly; removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/skystop_falsify_XXXXXX";
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory in " + tmpl);
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The vehicle and safety figures the generators and the observability rule use, from the
/// same asset files every trial loads.
VehicleLimits ProbeLimits(const std::string& scratch, const Overrides& overrides) {
  const std::string probe = scratch + "/probe.yaml";
  WriteFileAtomic(probe,
                  "name: probe\nbounds: {min: [-1, -1, 0], max: [1, 1, 2]}\n"
                  "start: {position: [0, 0, 1], yaw_deg: 0}\ngoal: {position: [0.5, 0, 1], radius: 0.2}\n");
  const TrialConfig cfg = MakeTrialConfig(probe, "operator", safety::Method::kOn, 0, 0, overrides);
  VehicleLimits v;
  v.shape.radius = cfg.vehicle.Radius();
  v.shape.up = cfg.vehicle.rotor_z + 0.5 * cfg.vehicle.rotor_height;
  v.shape.down = 0.5 * cfg.vehicle.body_height;
  v.a_max = cfg.safety.a_max;
  v.map_resolution = cfg.sensor.map_resolution;
  return v;
}

void WriteFailure(const std::string& failures_dir, const Case& c, const Run& r,
                  const std::vector<std::string>& overrides) {
  const std::string d = failures_dir + "/" + FailureDirName(c.id, MethodName(r.mode));
  fs::create_directories(d);
  WriteFileAtomic(d + "/world.yaml", c.spec.world_yaml);
  WriteFileAtomic(d + "/pilot.yaml", c.spec.pilot_yaml);
  WriteFileAtomic(d + "/summary.json", SummaryJson(r.summary, 2) + "\n");
  WriteFileAtomic(d + "/command.txt",
                  ReplayCommand(MethodName(r.mode), std::to_string(c.spec.seed), Fixed(c.spec.max_time, 1), overrides) + "\n");
}

/// Writes cases.csv, falsify.json, report.md and plots/, and prints the last line.
void WriteOutputs(const std::string& out, const FalsifyMeta& meta, CsvTable* table, bool quiet) {
  SortCaseRows(meta.modes, table);
  WriteFileAtomic(out + "/cases.csv", CsvText(*table));
  WriteFileAtomic(out + "/falsify.json", FalsifyMetaJson(meta));
  WriteFalsifyReport(out, meta, *table);
  const Totals tot = CountTotals(*table);
  if (!quiet) std::fprintf(stderr, "skystop falsify: report in %s/report.md\n", out.c_str());
  std::printf("%s\n", LastLine(tot).c_str());
}

/// The campaign's failures into place, its tables, report and last line, and the run
/// directory marked complete.
void Publish(const FalsifyOptions& o, const FalsifyMeta& meta, RunDir* out, CsvTable* table) {
  WriteOutputs(out->work(), meta, table, o.quiet);
  out->Commit();
}

/// What a campaign flies, fixed before it starts.
struct CampaignSetup {
  std::vector<Island> islands;  ///< this shard's
  std::vector<std::string> modes;
  uint64_t seed = 0;
  int jobs = 1;
  bool quiet = false;
  VehicleLimits limits;
  std::vector<std::string> builtin_worlds;
  std::string scratch;  ///< where the cases' files are written to fly from
  Overrides overrides;  ///< the `--set` in force
  int branches = 0;     ///< --branches
};

/// A campaign in flight: the random draws of every island, then search rounds until every
/// island has spent its budget. Each batch flies in parallel; what the next round does
/// depends only on results already in, so --jobs changes nothing.
class Campaign {
 public:
  explicit Campaign(CampaignSetup setup) : s_(std::move(setup)), by_island_(s_.islands.size()) {
    for (const Island& is : s_.islands) total_runs_ += static_cast<size_t>(is.size) * s_.modes.size();
  }

  void Run() {
    t0_ = WallMicros();
    std::vector<Case*> batch;
    for (size_t k = 0; k < s_.islands.size(); ++k)
      for (int slot = 0; slot < s_.islands[k].n_random; ++slot) batch.push_back(AddCase(k, slot, -1, nullptr));
    Fly(batch);
    for (int round = 0;; ++round) {
      batch = SearchRound(round);
      if (batch.empty()) break;
      Fly(batch);
    }
    if (!s_.quiet) FinishProgress(done_runs_, total_runs_, Status(), t0_);
  }

  const CampaignSetup& setup() const { return s_; }
  const std::deque<Case>& cases() const { return cases_; }
  double WallSeconds() const { return (WallMicros() - t0_) * 1e-6; }

 private:
  /// Generates one case (a random draw, or a step from `parent`) and writes its files.
  Case* AddCase(size_t k, int slot, int round, const Case* parent) {
    const Island& is = s_.islands[k];
    Case c;
    c.id = CaseId(is, slot);
    c.island = is;
    c.slot = slot;
    c.round = round;
    const uint64_t cs = CaseSeed(s_.seed, is, slot);
    if (parent) {
      // A step from the parent, with the parent's trial seed: only the parameters change.
      c.parent = parent->id;
      Rng rng(MixSeed(cs, 0xC41Dull));
      const double sigma = kFirstStep * std::pow(0.5, round);
      c.spec = BuildCase(is.family, Perturb(parent->spec.u, sigma, &rng), parent->spec.seed, c.id,
                         s_.limits.shape, s_.builtin_worlds, s_.limits.map_resolution);
    } else {
      Rng rng(MixSeed(cs, 0x5A3B1Eull));
      c.spec = BuildCase(is.family, SampleUnit(is.family, &rng), cs, c.id, s_.limits.shape, s_.builtin_worlds,
                         s_.limits.map_resolution);
    }
    c.runs.resize(s_.modes.size());
    const std::string d = s_.scratch + "/" + c.id;
    fs::create_directories(d);
    WriteFileAtomic(d + "/world.yaml", c.spec.world_yaml);
    WriteFileAtomic(d + "/pilot.yaml", c.spec.pilot_yaml);
    cases_.push_back(std::move(c));
    by_island_[k].push_back(&cases_.back());
    return &cases_.back();
  }

  /// Every island with budget left gives its worst cases one child each (random draws when
  /// nothing is left worth perturbing).
  std::vector<Case*> SearchRound(int round) {
    std::vector<Case*> batch;
    for (size_t k = 0; k < s_.islands.size(); ++k) {
      const int have = static_cast<int>(by_island_[k].size());
      const int want = std::min(kChildrenPerRound, s_.islands[k].size - have);
      if (want <= 0) continue;
      const std::vector<const Case*> pool(by_island_[k].begin(), by_island_[k].end());
      int slot = have;
      for (size_t p : PickParents(pool, want)) {
        Case* parent = by_island_[k][p];
        ++parent->times_parent;
        batch.push_back(AddCase(k, slot++, round, parent));
      }
      while (slot < have + want) batch.push_back(AddCase(k, slot++, -1, nullptr));
    }
    return batch;
  }

  /// Flies every case of the batch under every mode, in parallel.
  void Fly(const std::vector<Case*>& batch) {
    std::vector<std::pair<Case*, size_t>> work;
    for (Case* c : batch)
      for (size_t m = 0; m < s_.modes.size(); ++m) work.emplace_back(c, m);
    RunParallel(work.size(), s_.jobs, [&](size_t k) {
      Case* c = work[k].first;
      const std::string d = s_.scratch + "/" + c->id;
      falsify::Run r = FlyCase(d + "/world.yaml", d + "/pilot.yaml", c->spec, ParseMode(s_.modes[work[k].second], "--modes"), WallMicros,
                                  s_.overrides, s_.branches);
      if (r.mode != safety::Method::kOff && r.summary.collided && r.seen_at_contact) ++safety_hits_;
      for (const BranchRun& b : r.branches) safety_hits_ += b.run.summary.collided && b.run.seen_at_contact;
      c->runs[work[k].second] = std::move(r);
    }, s_.quiet, [this] { return Status(); }, t0_, done_runs_, total_runs_);
    done_runs_ += work.size();
    for (Case* c : batch) {
      c->start_clearance = c->runs[0].start_clearance;
      c->start_too_close = c->start_clearance < RequiredStartClearance(s_.limits);
    }
    // Branches become cases of their own (outside the search: nothing is perturbed from them).
    for (Case* c : batch)
      for (falsify::Run& r : c->runs) {
        for (const BranchRun& b : r.branches) cases_.push_back(BranchCase(*c, b));
        r.branches.clear();
      }
  }

  std::string Status() const { return std::to_string(safety_hits_.load()) + " collisions with safety on so far"; }

  CampaignSetup s_;
  std::deque<Case> cases_;  // stable addresses
  std::vector<std::vector<Case*>> by_island_;
  size_t total_runs_ = 0, done_runs_ = 0;
  std::atomic<int> safety_hits_{0};
  long t0_ = 0;
};

int Falsify(const FalsifyOptions& o, const std::string& command) {
  try {
    // Validate everything before any work or any file.
    CampaignSetup setup;
    const std::vector<std::string> families = ParseFamilies(o.families);
    setup.modes = ParseModes(o.modes, "--modes");
    setup.overrides = ParseSetsAndFaults(o.sets, o.faults);
    for (const Override& v : setup.overrides)
      if (v.section == "operator")
        throw InputError("--set " + v.Text() + ": operator.* does not apply to falsify (each case draws its own pilot: "
                         "a script, or the operator model with its speed, lookahead, margin, noise and reaction "
                         "as search dimensions)");
    if (o.trials < 1 || o.trials > 100000)
      throw InputError("--trials: expected a number of cases from 1 to 100000, got " + std::to_string(o.trials));
    if (o.seed < 0) throw InputError("--seed: expected a seed >= 0, got " + std::to_string(o.seed));
    if (o.jobs_given && o.jobs < 1) throw InputError("--jobs: expected at least 1, got " + std::to_string(o.jobs));
    const Shard shard = ParseShard(o.shard, "--shard");
    CheckOutParent(o.out);
    setup.jobs = o.jobs_given ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (std::find(families.begin(), families.end(), "arena") != families.end())
      for (const char* w : {"forest", "warehouse"}) setup.builtin_worlds.push_back(ReadFile(ResolveWorldPath(w)));
    else
      setup.builtin_worlds = {"", ""};
    RunDir out = PrepareRunDir(o.out, "--out", o.force, "falsify", command);

    ScratchDir scratch;
    setup.scratch = scratch.path();
    setup.limits = ProbeLimits(scratch.path(), setup.overrides);
    setup.seed = static_cast<uint64_t>(o.seed);
    setup.quiet = o.quiet;
    setup.branches = o.branches;
    for (const Island& is : PlanIslands(families, o.trials))
      if (is.index % shard.count == shard.index) setup.islands.push_back(is);
    Campaign campaign(std::move(setup));
    try {
      campaign.Run();
    } catch (const Interruption& e) {
      throw Interruption(std::string(e.what()) + "; " + out.KeptNote());
    }
    const CampaignSetup& done = campaign.setup();

    FalsifyMeta meta;
    meta.families = families;
    meta.modes = done.modes;
    meta.trials = o.trials;
    meta.seed = o.seed;
    meta.shards = {shard.Text()};
    meta.wall_s = campaign.WallSeconds();
    meta.jobs = done.jobs;
    meta.command = command;
    meta.branches = o.branches;
    meta.hull_radius = done.limits.shape.radius;
    meta.required_start_clearance = RequiredStartClearance(done.limits);
    for (const Override& v : done.overrides) meta.overrides.push_back(v.Text());

    CsvTable table{CaseColumns(), {}, {}};
    const std::string failures = out.work() + "/failures";
    fs::create_directories(failures);
    for (const Case& c : campaign.cases())
      for (const falsify::Run& r : c.runs) {
        table.rows.push_back(CaseRow(c, r));
        if ((r.mode != safety::Method::kOff || o.record_off) && r.summary.collided) WriteFailure(failures, c, r, meta.overrides);
      }
    Publish(o, meta, &out, &table);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop falsify: %s\n", e.what());
    return 2;
  }
}

int Merge(const FalsifyOptions& o, const std::string& command, const std::vector<std::string>& other_flags) {
  try {
    if (!other_flags.empty())
      throw InputError("--merge: the campaign comes from the parts; " + other_flags.front() + " does not apply");
    CheckOutParent(o.out);
    FalsifyMeta meta;
    CsvTable table;
    std::set<std::string> keys, shards;
    std::vector<std::unique_ptr<ReadLock>> reading;  // each part read as one run, to the last copy
    for (const std::string& d : o.merge) reading.push_back(std::make_unique<ReadLock>(d));
    for (size_t i = 0; i < o.merge.size(); ++i) {
      const std::string& d = o.merge[i];
      CheckRunDirComplete(d, "falsify");
      const FalsifyMeta m = ReadFalsifyMeta(d + "/falsify.json");
      const CsvTable t = ReadCsv(d + "/cases.csv");
      ValidateCases(t, d + "/cases.csv", m);
      if (i == 0) {
        meta = m;
        meta.shards.clear();
        meta.wall_s = 0;
        table.header = t.header;
      } else {
        if (m.families != meta.families || m.modes != meta.modes || m.trials != meta.trials || m.seed != meta.seed ||
            m.overrides != meta.overrides || m.branches != meta.branches)
          throw InputError(d + "/falsify.json: fields 'families'/'modes'/'trials'/'seed'/'branches': expected the same as in " +
                           o.merge[0] + " (parts of one campaign, with the same --set)");
        if (t.header != table.header) throw InputError(d + "/cases.csv: columns differ from " + o.merge[0]);
      }
      for (const std::string& s : m.shards)
        if (!shards.insert(s).second) throw InputError(d + ": shard " + s + " appears in two parts");
      meta.shards.insert(meta.shards.end(), m.shards.begin(), m.shards.end());
      meta.wall_s += m.wall_s;
      const int cc = t.Col("case"), cm = t.Col("mode");
      if (cc < 0 || cm < 0) throw InputError(d + "/cases.csv: missing the case or mode column");
      for (const auto& r : t.rows) {
        if (!keys.insert(r[cc] + "/" + r[cm]).second)
          throw InputError(d + "/cases.csv: case " + r[cc] + " under " + r[cm] + " appears in two parts");
        table.rows.push_back(r);
      }
    }
    bool in_place = false;
    for (const std::string& d : o.merge) {
      std::error_code ec;
      in_place = in_place || fs::equivalent(d, o.out, ec);
    }
    if (o.force) RefuseOutOverParts(o.out, o.merge, "--out");  // before anything is removed
    for (const std::string& d : o.merge)  // a link, FIFO or device anywhere: refused before any copy
      if (std::error_code ec; fs::exists(fs::symlink_status(d + "/failures", ec))) RequireRegularTree(d + "/failures");
    RunDir out = in_place ? InPlaceRunDir(o.out, "--out", "falsify", command)
                          : PrepareRunDir(o.out, "--out", o.force, "falsify", command);
    meta.command = command;
    // Staged whole (in place, beside the part's own failures, which are copied in too).
    StagingDir failures(out.work(), "failures");
    for (const std::string& d : o.merge)
      if (std::error_code ec; fs::exists(fs::symlink_status(d + "/failures", ec))) CopyTree(d + "/failures", failures.path());
    failures.Publish();
    Publish(o, meta, &out, &table);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop falsify: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterFalsify(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<FalsifyOptions>();
  std::string families;
  for (const auto& f : FamilyNames()) families += (families.empty() ? "" : ", ") + f;
  CLI::App* sub = root.add_subcommand(
      "falsify", "Search generated cases for collisions the safety net lets through");
  sub->add_option("--families", o->families, "all, or a comma-separated list of: " + families)->capture_default_str();
  sub->add_option("--modes", o->modes, "comma-separated safety modes to fly every case under (off, on, brake, limiter) or all")
      ->capture_default_str();
  sub->add_option("--trials", o->trials, "number of cases (split evenly over the families)")->check(IntRangeCheck(1, 1000000))->capture_default_str();
  sub->add_option("--seed", o->seed, "campaign seed: the same seed gives the same cases")->check(SeedCheck())->capture_default_str();
  CLI::Option* jobs = sub->add_option("--jobs", o->jobs, "parallel trials, 1..256 (default: the number of hardware threads)")
                         ->check(IntRangeCheck(1, 256));
  sub->add_option("--shard", o->shard, "I/N: fly only the islands of cases with island mod N == I");
  sub->add_option("--merge", o->merge, "merge these falsify (shard) directories into --out instead of flying")
      ->expected(1, -1);
  sub->add_option("--out", o->out, "output directory (its parent must exist)")->required();
  sub->add_flag("--quiet", o->quiet, "no progress bar");
  sub->add_option("--branches", o->branches,
                  "also fly each run with a safety mode up to 6 more times from the state it was in 1 s before its "
                  "closest approach, the sticks taken over by a push at that obstacle (0.3, 1 m/s, full stick; "
                  "1 m/s at +-60 deg; 0.1 m/s), without flying the case again from the start")
      ->check(IntRangeCheck(0, kMaxBranches))->capture_default_str();
  sub->add_flag("--record-off", o->record_off,
                "also write failures/<case>-off/ for the collisions with safety off (what the unassisted pilot hits)");
  AddSetOption(sub, &o->sets, &o->faults);
  sub->add_flag("--force", o->force, "--out may hold an earlier campaign: empty it first");
  sub->footer(
      "Writes DIR/cases.csv, DIR/report.md, DIR/falsify.json, DIR/plots/ and, for every collision\n"
      "under a safety mode other than off, DIR/failures/<case>-<mode>/ with world.yaml, pilot.yaml,\n"
      "summary.json and command.txt (run it inside that directory to replay the collision).\n\n"
      "Examples:\n"
      "  skystop falsify --trials 2000 --out runs/falsify\n"
      "  skystop falsify --families pole,wall --modes off,on,brake --trials 300 --seed 7 --out runs/pw\n"
      "  skystop falsify --trials 500 --branches 6 --out runs/branched\n"
      "  skystop falsify --trials 2000 --shard 0/2 --out runs/s0   (and 1/2 into runs/s1 elsewhere)\n"
      "  skystop falsify --merge runs/s0 runs/s1 --out runs/falsify");
  commands->push_back({sub, [o, sub, jobs] {
                         o->jobs_given = jobs->count() > 0;
                         if (!o->merge.empty()) {
                           std::vector<std::string> other;
                           for (const char* f : {"--families", "--modes", "--trials", "--seed", "--shard", "--jobs", "--set", "--fault", "--branches"})
                             if (sub->count(f)) other.push_back(f);
                           return Merge(*o, CommandLine(sub), other);
                         }
                         return Falsify(*o, CommandLine(sub));
                       }});
}

}  // namespace skystop::app
