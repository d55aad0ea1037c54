#include "app/report.h"

#include "app/campaign.h"
#include "app/figures.h"
#include "app/io.h"
#include "app/sweep.h"
#include "engine/assets.h"
#include "engine/errors.h"
#include "engine/number.h"
#include "engine/text.h"
#include "engine/param_table.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace skystop::app {
namespace fs = std::filesystem;


namespace {
// The one number grammar (engine/number.h); "nan" is a figure with no value.
bool IsNumber(const std::string& v, bool integer) {
  if (v == "nan") return !integer;
  double d = 0;
  long long i = 0;
  return integer ? ParseInt64(v, &i, 0) : ParseDecimal(v, &d);
}

// What a cell of kind `kind` must hold, or nullptr when `v` holds it.
const char* CellProblem(CsvKind kind, const std::string& v) {
  switch (kind) {
    case CsvKind::kText: return nullptr;
    case CsvKind::kNumber: return IsNumber(v, false) ? nullptr : "a finite number";
    case CsvKind::kNonNegative: {
      double d = 0;
      return v == "nan" || (ParseDecimal(v, &d) && d >= 0) ? nullptr : "a finite number >= 0";
    }
    case CsvKind::kInteger: return IsNumber(v, true) ? nullptr : "an integer in [0, 2^63)";
    case CsvKind::kOptionalNumber: return v.empty() || IsNumber(v, false) ? nullptr : "a finite number or nothing";
    case CsvKind::kOptionalInteger: return v.empty() || IsNumber(v, true) ? nullptr : "an integer in [0, 2^63) or nothing";
    case CsvKind::kBool: return v == "true" || v == "false" ? nullptr : "true or false";
    case CsvKind::kOutcome:
      return v == "success" || v == "collision" || v == "timeout" || v == "out_of_bounds"
                 ? nullptr
                 : "success, collision, timeout or out_of_bounds";
    case CsvKind::kMode:
      return v == "off" || v == "on" || v == "brake" || v == "limiter" ? nullptr : "off, on, brake or limiter";
    case CsvKind::kStopKind: return v == "escape" || v == "fallback" ? nullptr : "escape or fallback";
  }
  return nullptr;
}
}  // namespace

bool IsCsvNumber(const std::string& v) { return IsNumber(v, false); }

void ValidateCsv(const CsvTable& t, const std::string& path, const std::vector<CsvColumn>& columns) {
  std::set<std::string> names;
  for (const std::string& h : t.header)
    if (!names.insert(h).second)
      throw InputError(path + ":1: column '" + EscapeForTerminal(h) + "': given twice in the header (each column once)");
  for (const CsvColumn& c : columns) {
    const int i = t.Col(c.name);
    if (i < 0) throw InputError(path + ":1: column '" + c.name + "': missing from the header");
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string& v = t.rows[r][i];
      if (const char* expected = CellProblem(c.kind, v))
        throw InputError(t.Where(path, r) + ": column '" + c.name + "': expected " + expected + ", got '" +
                         EscapeForTerminal(v) + "'");
    }
  }
}

const std::vector<CsvColumn>& TrialCsvColumns() {
  static const std::vector<CsvColumn> k = {
      {"world", CsvKind::kText}, {"pilot", CsvKind::kText}, {"safety", CsvKind::kMode},
      {"seed", CsvKind::kInteger}, {"outcome", CsvKind::kOutcome}, {"collided", CsvKind::kBool},
      {"time_s", CsvKind::kNonNegative}, {"mean_speed_mps", CsvKind::kNonNegative},
      {"mean_obstacle_distance_m", CsvKind::kNonNegative}, {"min_obstacle_distance_m", CsvKind::kNonNegative},
      {"stops_issued", CsvKind::kInteger}, {"failure_mode", CsvKind::kText},
      {"intervention_time_s", CsvKind::kNonNegative}, {"controlled_mean_speed_mps", CsvKind::kNonNegative}};
  return k;
}

const std::vector<CsvColumn>& StopCsvColumns() {
  static const std::vector<CsvColumn> k = {
      {"world", CsvKind::kText}, {"pilot", CsvKind::kText}, {"safety", CsvKind::kMode},
      {"seed", CsvKind::kInteger}, {"t", CsvKind::kNonNegative}, {"speed_mps", CsvKind::kNonNegative},
      {"obstacle_distance_m", CsvKind::kNonNegative}, {"angle_deg", CsvKind::kNumber},
      {"c_stop", CsvKind::kNumber}, {"kind", CsvKind::kStopKind}, {"plan_time_us", CsvKind::kNonNegative},
      {"candidates_tried", CsvKind::kInteger}};
  return k;
}

// ---------------------------------------------------------------- one part, checked

namespace {

// The trial numbers i (seed BASE + i) the part's shards fly; InputError for a bad shard.
std::vector<bool> PartTrials(const std::string& path, const ExperimentMeta& m) {
  std::vector<bool> flies(static_cast<size_t>(m.trials), false);
  if (m.shards.empty()) throw InputError(path + ": field 'shards': expected the shards this part flew (I/N)");
  for (const std::string& text : m.shards) {
    Shard sh;
    try {
      sh = ParseShard(text, "shard");
    } catch (const InputError&) {
      throw InputError(path + ": field 'shards': expected I/N with 0 <= I < N <= 100000, got '" +
                       EscapeForTerminal(text) + "'");
    }
    for (long long i = sh.index; i < m.trials; i += sh.count) flies[static_cast<size_t>(i)] = true;
  }
  return flies;
}

// A row's trial: world, mode, seed (canonical digits) and sweep cells.
std::string TrialKey(const CsvTable& t, const ExperimentMeta& m, const std::vector<std::string>& r) {
  long long seed = 0;
  ParseInt64(r[t.Col("seed")], &seed, 0);
  std::string k = r[t.Col("world")] + '\n' + r[t.Col("safety")] + '\n' + std::to_string(seed);
  for (const std::string& c : AxisCells(t, m.sweep, r)) k += '\n' + c;
  return k;
}

// Per mode, the sweep cells of every grid point it flies (one empty entry without a sweep).
std::map<std::string, std::vector<std::vector<std::string>>> FlownCells(const ExperimentMeta& m) {
  std::map<std::string, std::vector<std::vector<std::string>>> out;
  const auto points = GridPoints(m.sweep);
  for (const std::string& mode : m.modes) {
    const std::vector<bool> flown = FlownPoints(mode, m.sweep, points);
    for (size_t p = 0; p < points.size(); ++p)
      if (flown[p]) out[mode].push_back(PointCells(mode, m.sweep, points[p]));
  }
  return out;
}

std::string Names(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + EscapeForTerminal(x);
  return s;
}

// Checks one trial row's world, mode, seed and grid point against what the part flew.
void CheckTrialRow(const std::string& where, const CsvTable& t, const ExperimentMeta& m, const std::vector<bool>& flies,
                   const std::map<std::string, std::vector<std::vector<std::string>>>& cells,
                   const std::vector<std::string>& r) {
  auto bad = [&](const char* column, const std::string& expected, const std::string& got) {
    throw InputError(where + ": column '" + column + "': expected " + expected + ", got '" + EscapeForTerminal(got) + "'");
  };
  const std::string& w = r[t.Col("world")];
  const std::string& mode = r[t.Col("safety")];
  if (std::find(m.world_names.begin(), m.world_names.end(), w) == m.world_names.end())
    bad("world", "a world the experiment flew (" + Names(m.world_names) + ")", w);
  if (!cells.count(mode)) bad("safety", "a mode the experiment flew (" + Names(m.modes) + ")", mode);
  long long seed = 0;
  ParseInt64(r[t.Col("seed")], &seed, 0);
  const long long i = seed - m.seed;  // ReadMeta keeps seed + trials below 2^63
  if (seed < m.seed || i >= m.trials || !flies[static_cast<size_t>(i)])
    bad("seed", "a seed this part flew (" + std::to_string(m.seed) + " + i, i in [0, " + std::to_string(m.trials) +
                    ") of its shards " + Names(m.shards) + ")",
        r[t.Col("seed")]);
  const std::vector<std::string> at = AxisCells(t, m.sweep, r);
  const auto& ok = cells.at(mode);
  if (std::find(ok.begin(), ok.end(), at) == ok.end())
    bad(m.sweep.empty() ? "safety" : m.sweep.front().name.c_str(), "a grid point the mode flies", Names(at));
}

// The first trial the part flies that `have` lacks (`have` holds only trials it flies).
std::string FirstMissing(const ExperimentMeta& m, const std::vector<bool>& flies,
                         const std::map<std::string, std::vector<std::vector<std::string>>>& cells,
                         const std::set<std::string>& have) {
  for (const std::string& w : m.world_names)
    for (const auto& [mode, points] : cells)
      for (size_t i = 0; i < flies.size(); ++i) {
        if (!flies[i]) continue;
        for (const auto& p : points) {
          std::string k = w + '\n' + mode + '\n' + std::to_string(m.seed + static_cast<long long>(i));
          for (const std::string& c : p) k += '\n' + c;
          if (!have.count(k))
            return "world " + EscapeForTerminal(w) + " under " + mode + ", seed " +
                   std::to_string(m.seed + static_cast<long long>(i)) + (p.empty() ? "" : " at " + Names(p));
        }
      }
  return "";
}

}  // namespace

void ValidatePart(const std::string& dir, const ExperimentMeta& m, const CsvTable& trials, const CsvTable& stops) {
  const std::string tpath = dir + "/trials.csv", spath = dir + "/stops.csv";
  const std::vector<bool> flies = PartTrials(dir + "/experiment.json", m);
  const auto cells = FlownCells(m);
  std::map<std::string, std::pair<long long, size_t>> issued;  // trial -> (stops_issued, row)
  std::set<std::string> have;
  const int cn = trials.Col("stops_issued");
  for (size_t r = 0; r < trials.rows.size(); ++r) {
    const auto& row = trials.rows[r];
    CheckTrialRow(trials.Where(tpath, r), trials, m, flies, cells, row);
    const std::string key = TrialKey(trials, m, row);
    if (!have.insert(key).second) throw InputError(trials.Where(tpath, r) + ": the same trial is given twice");
    long long n = 0;
    ParseInt64(row[cn], &n, 0);
    issued[key] = {n, r};
  }
  // Every trial the part flies, once: worlds x seeds x (modes at their grid points).
  if (const std::string missing = FirstMissing(m, flies, cells, have); !missing.empty())
    throw InputError(tpath + ": expected a row for every trial the part flew, " + missing + " is missing");
  std::map<std::string, long long> counted;
  for (size_t r = 0; r < stops.rows.size(); ++r) {
    const std::string key = TrialKey(stops, m, stops.rows[r]);
    auto it = issued.find(key);
    if (it == issued.end())
      throw InputError(stops.Where(spath, r) + ": expected a stop of a trial in trials.csv, got one of no trial there");
    if (++counted[key] > it->second.first)
      throw InputError(stops.Where(spath, r) + ": expected at most " + std::to_string(it->second.first) +
                       " stops of this trial (its stops_issued in trials.csv), got more");
  }
  for (const auto& [key, v] : issued)
    if (counted[key] != v.first)
      throw InputError(trials.Where(tpath, v.second) + ": column 'stops_issued': expected the " +
                       std::to_string(counted[key]) + " stops stops.csv holds of this trial, got " +
                       std::to_string(v.first));
}

// ---------------------------------------------------------------- meta

std::string MetaJson(const ExperimentMeta& m) {
  nlohmann::ordered_json j;
  j["worlds"] = m.worlds;
  j["world_names"] = m.world_names;
  j["modes"] = m.modes;
  j["pilot"] = m.pilot;
  j["seed"] = m.seed;
  j["trials"] = m.trials;
  j["shards"] = m.shards;
  j["wall_s"] = std::round(m.wall_s * 100) / 100;
  j["jobs"] = m.jobs;
  j["command"] = m.command;
  j["overrides"] = m.overrides;
  nlohmann::ordered_json sweep = nlohmann::ordered_json::array();
  for (const SweepAxis& a : m.sweep) sweep.push_back({{"name", a.name}, {"values", a.values}});
  j["sweep"] = sweep;
  return j.dump(2) + "\n";
}

namespace {
constexpr long long kMaxSeed = 9223372036854775807ll;  // 2^63 - 1
}  // namespace

long long JsonInteger(const nlohmann::json& j, const char* key, const std::string& path, long long lo, long long hi) {
  const nlohmann::json& v = j.at(key);
  bool in = false;
  if (v.is_number_unsigned()) {  // nlohmann's reading of a non-negative integer literal
    const unsigned long long u = v.get<unsigned long long>();
    in = hi >= 0 && u <= static_cast<unsigned long long>(hi) && static_cast<long long>(u) >= lo;
  } else if (v.is_number_integer()) {
    in = v.get<long long>() >= lo && v.get<long long>() <= hi;
  }
  if (!in)
    throw InputError(path + ": field '" + key + "': expected an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got " + EscapeForTerminal(v.dump()));
  return v.get<long long>();
}

ExperimentMeta ReadMeta(const std::string& path) {
  const std::string text = ReadFileOr(path, "is this an experiment directory?");
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    ExperimentMeta m;
    m.worlds = j.at("worlds").get<std::vector<std::string>>();
    m.world_names = j.at("world_names").get<std::vector<std::string>>();
    m.modes = j.at("modes").get<std::vector<std::string>>();
    m.pilot = j.at("pilot").get<std::string>();
    m.seed = JsonInteger(j, "seed", path, 0, kMaxSeed);
    m.trials = static_cast<int>(JsonInteger(j, "trials", path, 1, 100000));
    if (m.seed > kMaxSeed - m.trials)
      throw InputError(path + ": field 'seed': expected seed + trials below 2^63, got " + std::to_string(m.seed) +
                       " + " + std::to_string(m.trials));
    m.shards = j.at("shards").get<std::vector<std::string>>();
    m.wall_s = j.at("wall_s").get<double>();
    m.jobs = j.contains("jobs") ? static_cast<int>(JsonInteger(j, "jobs", path, 0, 100000)) : 0;
    m.command = j.value("command", "");
    m.overrides = j.value("overrides", std::vector<std::string>{});
    if (j.contains("sweep"))
      for (const auto& a : j.at("sweep"))
        m.sweep.push_back({a.at("name").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    // Values as experiment writes them: trials -1 or a mode "maybe" were accepted.
    auto bad = [&](const char* field, const std::string& what) {
      throw InputError(path + ": field '" + field + "': expected " + what);
    };
    if (m.trials < 1 || m.trials > 100000) bad("trials", "an integer in [1, 100000]");
    if (m.seed < 0) bad("seed", "a non-negative integer");
    if (m.modes.empty()) bad("modes", "a list of safety modes");
    for (const std::string& mode : m.modes)
      if (mode != "off" && mode != "on" && mode != "brake" && mode != "limiter")
        bad("modes", "off, on, brake or limiter, got '" + mode + "'");
    if (m.world_names.empty() || m.world_names.size() != m.worlds.size())
      bad("world_names", "one name per world");
    if (std::set<std::string>(m.modes.begin(), m.modes.end()).size() != m.modes.size())
      bad("modes", "each mode once");
    if (std::set<std::string>(m.world_names.begin(), m.world_names.end()).size() != m.world_names.size())
      bad("world_names", "each world once");
    for (const std::string& w : m.world_names)
      if (const std::string why = NameProblem(w); !why.empty()) bad("world_names", why);
    if (!std::isfinite(m.wall_s) || m.wall_s < 0) bad("wall_s", "a number of seconds >= 0");
    return m;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": not a valid experiment.json (" + std::string(e.what()) + ")");
  }
}

void SortRows(const ExperimentMeta& m, CsvTable* trials, CsvTable* stops) {
  auto rank = [](const std::vector<std::string>& v, const std::string& s) {
    return static_cast<int>(std::find(v.begin(), v.end(), s) - v.begin());
  };
  auto sorter = [&](const CsvTable& t, int tcol) {
    const int w = t.Col("world"), s = t.Col("safety"), d = t.Col("seed");
    std::vector<int> axes;  // the sweep's columns: the grid point sorts after the world
    for (const SweepAxis& a : m.sweep) axes.push_back(t.Col(a.name));
    // An empty cell (a trial standing for every value of the key) sorts with the first value,
    // where it was flown.
    auto point = [=, &m](const std::vector<std::string>& r) {
      std::vector<int> p;
      for (size_t i = 0; i < axes.size(); ++i)
        p.push_back(axes[i] < 0 || r[axes[i]].empty() ? 0 : rank(m.sweep[i].values, r[axes[i]]));
      return p;
    };
    return [=, &m](const std::vector<std::string>& a, const std::vector<std::string>& b) {
      const auto ka = std::make_tuple(rank(m.world_names, a[w]), point(a), rank(m.modes, a[s]),
                                      std::stoll(a[d]), tcol >= 0 ? std::stod(a[tcol]) : 0.0);
      const auto kb = std::make_tuple(rank(m.world_names, b[w]), point(b), rank(m.modes, b[s]),
                                      std::stoll(b[d]), tcol >= 0 ? std::stod(b[tcol]) : 0.0);
      return ka < kb;
    };
  };
  std::stable_sort(trials->rows.begin(), trials->rows.end(), sorter(*trials, -1));
  std::stable_sort(stops->rows.begin(), stops->rows.end(), sorter(*stops, stops->Col("t")));
}

// ---------------------------------------------------------------- statistics

namespace {

struct Stat {
  double mean = NAN, sd = NAN;
  int n = 0;
};

Stat MeanSd(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  return s;
}

std::string Fmt(const Stat& s, int prec = 2) {
  if (s.n == 0) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f ± %.*f", prec, s.mean, prec, s.sd);
  return b;
}


struct PaperRow {
  const char* success;
  const char *velocity, *distance, *min_distance;
};
struct PaperStops {
  const char *stops, *velocity, *distance;
};
// The paper's Table I and II (../shared/spec/paper-notes.md).
const std::map<std::string, PaperRow> kPaperTable1 = {
    {"forest/on", {"90 %", "1.37 ± 0.18", "1.61 ± 0.11", "0.54 ± 0.13"}},
    {"forest/off", {"20 %", "1.69 ± 0.18", "1.44 ± 0.22", "0.39 ± 0.16"}},
    {"warehouse/on", {"100 %", "1.73 ± 0.07", "1.89 ± 0.11", "0.47 ± 0.08"}},
    {"warehouse/off", {"20 %", "1.80 ± 0.15", "1.82 ± 0.20", "0.32 ± 0.13"}}};
const std::map<std::string, PaperStops> kPaperTable2 = {
    {"forest", {"6 ± 1", "1.84 ± 0.12", "1.39 ± 0.09"}},
    {"warehouse", {"4 ± 1", "1.97 ± 0.04", "1.37 ± 0.08"}}};

const char* ModeLabel(const std::string& m) {
  if (m == "on") return "on (the paper's method)";
  if (m == "off") return "off (no safety)";
  if (m == "brake") return "brake (same trigger, straight braking)";
  if (m == "limiter") return "limiter (PX4-style velocity limiting)";
  return m.c_str();
}


}  // namespace

void Wilson95(int k, int n, double* lo, double* hi) {
  if (n == 0) {
    *lo = *hi = NAN;
    return;
  }
  const double z = 1.959964, p = double(k) / n, z2 = z * z;
  const double c = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double h = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  *lo = std::max(0.0, c - h);
  *hi = std::min(1.0, c + h);
}

void MeanInterval95(const std::vector<double>& v, double* lo, double* hi) {
  *lo = *hi = NAN;
  if (v.size() < 2) return;
  // Student's t, 97.5 % quantile: the table to 30 degrees of freedom, then the Cornish-Fisher
  // expansion about the normal quantile (within 1e-3 of the exact value beyond 30).
  static const double kT[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  const double df = static_cast<double>(v.size() - 1), z = 1.959964;
  const double t = df <= 30 ? kT[v.size() - 2]
                            : z + (z * z * z + z) / (4 * df) +
                                  (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * df * df);
  double sum = 0, ss = 0;
  for (double x : v) sum += x;
  const double mean = sum / v.size();
  for (double x : v) ss += (x - mean) * (x - mean);
  const double half = t * std::sqrt(ss / df / v.size());
  *lo = mean - half;
  *hi = mean + half;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(idx));
  const double f = idx - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

bool RunGnuplot(const std::string& plot_dir, const std::string& script) {
  WriteFileAtomic(plot_dir + "/plots.gp", script);
  const std::string cmd = "gnuplot " + ShellQuote(plot_dir + "/plots.gp") + " 2> " + ShellQuote(plot_dir + "/gnuplot.log");
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "skystop: gnuplot failed (see %s/gnuplot.log); the tables are written\n", plot_dir.c_str());
    return false;
  }
  return true;
}

// ---------------------------------------------------------------- stop cost

const std::vector<CsvColumn>& StopCostCsvColumns() {
  static const std::vector<CsvColumn> k = {
      {"stop_s", CsvKind::kNonNegative},      {"await_neutral_s", CsvKind::kNonNegative},
      {"recovery_s", CsvKind::kNonNegative},  {"refused_s", CsvKind::kNonNegative},
      {"refusals", CsvKind::kInteger},        {"held_s", CsvKind::kNonNegative},
      {"handed_back", CsvKind::kBool},   {"restop", CsvKind::kBool}};
  return k;
}

namespace {

/// The report's "Where a stop's time goes" section and its plot data (stops.csv written
/// before the per-stop cost columns existed: the section says so and is empty).
std::string StopCostSection(const CsvTable& stops, const ExperimentMeta& m) {
  std::ostringstream md;
  md << "\n## Where a stop's time goes\n\n";
  if (stops.Col("stop_s") < 0) {
    md << "This stops.csv has no per-stop cost columns (written by an older skystop).\n";
    return md.str();
  }
  const int sw = stops.Col("world"), ss = stops.Col("safety"), st = stops.Col("stop_s"),
            sa = stops.Col("await_neutral_s"), sr = stops.Col("recovery_s"),
            sf = stops.Col("refused_s"), sn = stops.Col("refusals"), sh = stops.Col("held_s"),
            sb = stops.Col("handed_back"), sx = stops.Col("restop");
  md << "Per stop, mean ± sd over the stops of each world and mode: the stop trajectory, then "
        "the hold split into the time before the pilot centred the sticks, the time with the "
        "sticks centred (the operator's recovery yaw, looking for a way on), and the time a "
        "command was refused by the hand-back rule (with the number of refused episodes). A "
        "re-stop is a stop issued within 2 s of the previous stop's hand-back.\n\n";
  md << "| world | mode | stops | stop trajectory (s) | before sticks centred (s) | recovery yaw (s) | refused (s) | refusals per stop | held per stop (s) | whole stop (s) | re-stops within 2 s | never handed back |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& w : m.world_names) {
    for (const std::string& mode : m.modes) {
      if (mode != "on" && mode != "brake") continue;
      std::vector<double> stop, await, rec, ref, nref, held, whole;
      int restops = 0, never = 0;
      for (const auto& r : stops.rows) {
        if (r[sw] != w || r[ss] != mode) continue;
        stop.push_back(std::stod(r[st]));
        await.push_back(std::stod(r[sa]));
        rec.push_back(std::stod(r[sr]));
        ref.push_back(std::stod(r[sf]));
        nref.push_back(std::stod(r[sn]));
        held.push_back(std::stod(r[sh]));
        whole.push_back(stop.back() + held.back());
        restops += r[sx] == "true";
        never += r[sb] != "true";
      }
      if (stop.empty()) continue;
      char rs[48];
      std::snprintf(rs, sizeof rs, "%d (%.0f %%)", restops, 100.0 * restops / stop.size());
      md << "| " << w << " | " << mode << " | " << stop.size() << " | " << Fmt(MeanSd(stop))
         << " | " << Fmt(MeanSd(await)) << " | " << Fmt(MeanSd(rec)) << " | " << Fmt(MeanSd(ref))
         << " | " << Fmt(MeanSd(nref)) << " | " << Fmt(MeanSd(held)) << " | "
         << Fmt(MeanSd(whole)) << " | " << rs << " | " << never << " |\n";
    }
  }
  return md.str();
}

}  // namespace

// ---------------------------------------------------------------- report

// ---------------------------------------------------------------- parameter sweep

namespace {

struct SweepCell {
  int n = 0, success = 0, collisions = 0;
  std::vector<double> speed, stops;
};

/// The trials of each (world, mode, axis cells as written: "" for a key the mode does not
/// read, so such a trial sits in one cell, not one per grid point).
std::map<std::vector<std::string>, SweepCell> SweepCells(const CsvTable& trials, const ExperimentMeta& m) {
  const int cw = trials.Col("world"), cs = trials.Col("safety"), co = trials.Col("outcome"),
            cv = trials.Col("mean_speed_mps"), cn = trials.Col("stops_issued"), ck = trials.Col("collided");
  for (const SweepAxis& a : m.sweep)
    if (trials.Col(a.name) < 0) throw InputError("trials.csv: expected a column '" + a.name + "' for the sweep");
  std::map<std::vector<std::string>, SweepCell> cells;
  for (const auto& r : trials.rows) {
    std::vector<std::string> key = {r[cw], r[cs]};
    for (const std::string& v : AxisCells(trials, m.sweep, r)) key.push_back(v);
    SweepCell& c = cells[key];
    ++c.n;
    c.success += r[co] == "success";
    c.collisions += r[ck] == "true";
    c.speed.push_back(std::stod(r[cv]));
    c.stops.push_back(std::stod(r[cn]));
  }
  return cells;
}

/// The sweep section's opening: the grid, and how a mode that does not read a key counts.
std::string SweepIntro(const ExperimentMeta& m) {
  std::ostringstream md;
  md << "## Parameter sweep\n\nThe same paired seeds flown at every point of the grid (";
  for (size_t i = 0; i < m.sweep.size(); ++i) {
    std::string v;
    for (const auto& x : m.sweep[i].values) v += (v.empty() ? "" : ", ") + x;
    md << (i ? " x " : "") << "`" << m.sweep[i].name << "`, " << AxisLabel(m.sweep[i].name) << ", in {" << v << "}";
  }
  md << ").";
  for (const std::string& mode : m.modes) {
    std::string keys;
    int unread = 0;
    for (const SweepAxis& a : m.sweep)
      if (!ModeReadsAxis(mode, a.name)) keys += (unread++ ? ", `" : "`") + a.name + "`";
    if (unread)
      md << " `" << mode << "` does not read " << keys << ": each of its trials is flown once for every value of "
         << (unread > 1 ? "those keys" : "it") << " (its cells empty in trials.csv, *any* below) and counted once.";
  }
  md << " The tables after this section pool every grid point, each trial counted once.\n\n";
  return md.str();
}

/// The sweep's table (one row per world, mode and the grid point's keys that mode reads;
/// figures.cpp plots it against each swept parameter); "" without a sweep.
std::string SweepSection(const CsvTable& trials, const ExperimentMeta& m) {
  if (m.sweep.empty()) return "";
  const std::map<std::vector<std::string>, SweepCell> cells = SweepCells(trials, m);
  std::ostringstream md;
  md << SweepIntro(m) << "| world | mode |";
  for (const SweepAxis& a : m.sweep) md << " `" << a.name << "` |";
  md << " n | success | 95 % interval | collisions | velocity (m/s) | stops per trial |\n|---|---|";
  for (size_t i = 0; i < m.sweep.size(); ++i) md << "---|";
  md << "---|---|---|---|---|---|\n";
  // Rows in the meta's order: world, grid point (first axis slowest), mode; a cell standing
  // for several grid points at the first of them.
  std::set<std::vector<std::string>> shown;
  for (const std::string& w : m.world_names)
    for (const auto& p : GridPoints(m.sweep))
      for (const std::string& mode : m.modes) {
        std::vector<std::string> key = {w, mode};
        const std::vector<std::string> point = PointCells(mode, m.sweep, p);
        key.insert(key.end(), point.begin(), point.end());
        auto it = cells.find(key);
        if (it == cells.end() || !shown.insert(key).second) continue;
        const SweepCell& c = it->second;
        double lo, hi;
        Wilson95(c.success, c.n, &lo, &hi);
        md << "| " << w << " | " << mode << " |";
        for (const auto& v : point) md << " " << (v.empty() ? "*any*" : v) << " |";
        md << " " << c.n << " | " << Fixed(100.0 * c.success / c.n, 0) << " % | " << Fixed(100 * lo, 0)
           << "-" << Fixed(100 * hi, 0) << " % | " << c.collisions << " | " << Fmt(MeanSd(c.speed)) << " | "
           << Fmt(MeanSd(c.stops), 1) << " |\n";
      }
  md << "\n";
  return md.str();
}

}  // namespace

Overrides FlownOverrides(const ExperimentMeta& m) {
  Overrides flown = ParseOverrides(m.overrides, "experiment.json: field 'overrides'", true);
  for (const SweepAxis& a : m.sweep)
    flown.push_back(ParseOverrides({a.name + "=" + a.values.front()}, "experiment.json: field 'sweep'", true).front());
  return flown;
}

namespace {

/// The report's opening: what was flown, how the tables read, the overrides.
std::string HeaderSection(const CsvTable& trials, const ExperimentMeta& m) {
  std::ostringstream md;
  md << "# skystop experiment report\n\n";
  md << "Pilot `" << m.pilot << "`, base seed " << m.seed << ", " << m.trials
     << " trials per world and safety mode (trial i flies seed " << m.seed
     << " + i under every mode: a paired comparison). " << trials.rows.size()
     << " trials in this report";
  if (m.shards.size() > 1) md << ", merged from " << m.shards.size() << " shards";
  char wall[64];
  std::snprintf(wall, sizeof wall, "%.1f", m.wall_s);
  md << "; wall time " << wall << " s (" << m.jobs << " jobs).\n\n";
  if (!m.command.empty()) md << "Command: `" << m.command << "`\n\n";
  md << "Success rates carry a 95 % Wilson interval. Velocity is the trial's mean speed; "
        "distance is the mean distance from the vehicle's centre to the nearest true "
        "obstacle surface over the trial (ground excluded), min distance its minimum. "
        "The paper's rows are its Tables I and II (10 human-flown trials per cell).\n\n";
  if (!m.overrides.empty()) {
    md << "Parameters overridden for every trial:";
    for (const std::string& o : m.overrides) md << " `" << o << "`";
    md << ".\n\n";
  }
  return md.str();
}

/// Table I (task completion) per world and mode, with the paper's rows.
std::string TableOneSection(const CsvTable& trials, const ExperimentMeta& m) {
  const int cw = trials.Col("world"), cs = trials.Col("safety"), co = trials.Col("outcome"), cv = trials.Col("mean_speed_mps"), cd = trials.Col("mean_obstacle_distance_m"), cm = trials.Col("min_obstacle_distance_m");
  std::ostringstream md;
  // Table I
  md << "## Table I: task completion\n\n";
  md << "| scenario | success rate | 95 % interval | velocity (m/s) | distance (m) | min distance (m) | n |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const std::string& w : m.world_names) {
    md << "| **" << w << "** | | | | | | |\n";
    for (const std::string& mode : m.modes) {
      int n = 0, k = 0;
      std::vector<double> vel, dist, mind;
      for (const auto& r : trials.rows) {
        if (r[cw] != w || r[cs] != mode) continue;
        ++n;
        k += r[co] == "success";
        vel.push_back(std::stod(r[cv]));
        dist.push_back(std::stod(r[cd]));
        mind.push_back(std::stod(r[cm]));
      }
      if (n == 0) continue;
      double lo, hi;
      Wilson95(k, n, &lo, &hi);
      char rate[32], ci[48];
      std::snprintf(rate, sizeof rate, "%.0f %%", 100.0 * k / n);
      std::snprintf(ci, sizeof ci, "%.0f–%.0f %%", 100 * lo, 100 * hi);
      md << "| " << ModeLabel(mode) << " | " << rate << " | " << ci << " | " << Fmt(MeanSd(vel))
         << " | " << Fmt(MeanSd(dist)) << " | " << Fmt(MeanSd(mind)) << " | " << n << " |\n";
      auto p = kPaperTable1.find(w + "/" + mode);
      if (p != kPaperTable1.end())
        md << "| *paper, " << (mode == "on" ? "enabled" : "disabled") << "* | *" << p->second.success
           << "* | | *" << p->second.velocity << "* | *" << p->second.distance << "* | *"
           << p->second.min_distance << "* | *10* |\n";
    }
  }

  return md.str();
}

/// Table II (stops issued) for the modes that stop, with the paper's rows and plan times.
std::string TableTwoSection(const CsvTable& trials, const CsvTable& stops, const ExperimentMeta& m) {
  const int cw = trials.Col("world"), cs = trials.Col("safety"), cn = trials.Col("stops_issued");
  const int sw = stops.Col("world"), ss = stops.Col("safety"), sv = stops.Col("speed_mps"), sd = stops.Col("obstacle_distance_m"), sp = stops.Col("plan_time_us"), sk = stops.Col("kind"), sc = stops.Col("candidates_tried");
  std::ostringstream md;
  // Table II
  md << "\n## Table II: stops issued (modes that stop)\n\n";
  md << "| environment | mode | stops per trial | velocity at stop (m/s) | obstacle distance at stop (m) | fallback stops | candidates tried | plan time median / p99 / worst (µs) |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& w : m.world_names) {
    for (const std::string& mode : m.modes) {
      if (mode != "on" && mode != "brake") continue;
      std::vector<double> per_trial, vel, dist, plan, cand;
      int fallback = 0;
      for (const auto& r : trials.rows)
        if (r[cw] == w && r[cs] == mode) per_trial.push_back(std::stod(r[cn]));
      if (per_trial.empty()) continue;
      for (const auto& r : stops.rows) {
        if (r[sw] != w || r[ss] != mode) continue;
        vel.push_back(std::stod(r[sv]));
        dist.push_back(std::stod(r[sd]));
        plan.push_back(std::stod(r[sp]));
        cand.push_back(std::stod(r[sc]));
        fallback += r[sk] == "fallback";
      }
      char pl[80];
      std::snprintf(pl, sizeof pl, "%.0f / %.0f / %.0f", Percentile(plan, 0.5), Percentile(plan, 0.99),
                    Percentile(plan, 1.0));
      md << "| " << w << " | " << mode << " | " << Fmt(MeanSd(per_trial), 1) << " | "
         << Fmt(MeanSd(vel)) << " | " << Fmt(MeanSd(dist)) << " | " << fallback << " of "
         << vel.size() << " | " << Fmt(MeanSd(cand), 1) << " | " << (plan.empty() ? "n/a" : pl)
         << " |\n";
      auto p = kPaperTable2.find(w);
      if (p != kPaperTable2.end() && mode == "on")
        md << "| *paper* | *enabled* | *" << p->second.stops << "* | *" << p->second.velocity
           << "* | *" << p->second.distance << "* | | | |\n";
    }
  }

  return md.str();
}

/// Where the speed goes: trial speed against the speed under the pilot's control.
std::string SpeedSection(const CsvTable& trials, const ExperimentMeta& m) {
  const int cw = trials.Col("world"), cs = trials.Col("safety"), cv = trials.Col("mean_speed_mps"), ct = trials.Col("time_s");
  std::ostringstream md;
  // Where the speed goes: the mean speed over a whole trial counts the time the vehicle was
  // being stopped or held; the speed under the pilot's control does not.
  const int ci = trials.Col("intervention_time_s"), cc = trials.Col("controlled_mean_speed_mps");
  if (ci >= 0 && cc >= 0) {
    md << "\n## Where the speed goes\n\n";
    md << "Mean speed over the whole trial against the mean speed while the pilot's commands "
          "flew the vehicle, and the time per trial the controller flew a stop or a hold "
          "instead. The paper does not say which speed its tables give.\n\n";
    md << "| world | mode | mean speed (m/s) | speed under the pilot's control (m/s) | time stopping or held per trial (s) | share of the trial |\n";
    md << "|---|---|---|---|---|---|\n";
    for (const std::string& w : m.world_names) {
      for (const std::string& mode : m.modes) {
        std::vector<double> v, vc, ti;
        double t_all = 0, t_int = 0;
        for (const auto& r : trials.rows) {
          if (r[cw] != w || r[cs] != mode) continue;
          v.push_back(std::stod(r[cv]));
          vc.push_back(std::stod(r[cc]));
          ti.push_back(std::stod(r[ci]));
          t_all += std::stod(r[ct]);
          t_int += std::stod(r[ci]);
        }
        if (v.empty()) continue;
        char share[32];
        std::snprintf(share, sizeof share, "%.0f %%", t_all > 0 ? 100.0 * t_int / t_all : 0.0);
        md << "| " << w << " | " << mode << " | " << Fmt(MeanSd(v)) << " | " << Fmt(MeanSd(vc)) << " | "
           << Fmt(MeanSd(ti), 1) << " | " << share << " |\n";
      }
    }
  }

  return md.str();
}

/// Outcomes and the failure modes of the trials that failed.
std::string OutcomesSection(const CsvTable& trials, const ExperimentMeta& m) {
  const int cw = trials.Col("world"), cs = trials.Col("safety"), co = trials.Col("outcome"), cf = trials.Col("failure_mode"), ct = trials.Col("time_s");
  std::ostringstream md;
  // Outcomes and failure modes
  md << "\n## Outcomes and how trials failed\n\n";
  md << "| world | mode | success | collision | timeout | out of bounds | failure modes | mean time (s) |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& w : m.world_names) {
    for (const std::string& mode : m.modes) {
      std::map<std::string, int> out, fail;
      std::vector<double> times;
      int n = 0;
      for (const auto& r : trials.rows) {
        if (r[cw] != w || r[cs] != mode) continue;
        ++n;
        ++out[r[co]];
        if (!r[cf].empty()) ++fail[r[cf]];
        times.push_back(std::stod(r[ct]));
      }
      if (n == 0) continue;
      std::string fm;
      for (const auto& [k, v] : fail) fm += (fm.empty() ? "" : "; ") + k + ": " + std::to_string(v);
      md << "| " << w << " | " << mode << " | " << out["success"] << " | " << out["collision"]
         << " | " << out["timeout"] << " | " << out["out_of_bounds"] << " | "
         << (fm.empty() ? "none" : fm) << " | " << Fmt(MeanSd(times), 1) << " |\n";
    }
  }
  md << "\nFailure modes: *collision while stopping* (the executed stop trajectory hit "
        "something: a map or tracking error), *collision during a fallback stop* (no safe "
        "escape was found), *collision in free flight* (the monitor did not trigger in time: "
        "an unobserved obstacle, or one the trigger judged safe), *timeout while held* (the "
        "operator kept asking for directions the hand-back rule refused), *timeout in flight*.\n";

  return md.str();
}

}  // namespace

bool WriteReport(const std::string& dir, const ExperimentMeta& m, const std::vector<long long>& draw_seeds) {
  // The figures are derived from the tables alone: none of an earlier report's may stay.
  fs::remove_all(dir + "/plots");
  const CsvTable trials = ReadCsv(dir + "/trials.csv");
  const CsvTable stops = ReadCsv(dir + "/stops.csv");
  std::ostringstream md;
  md << HeaderSection(trials, m) << SweepSection(trials, m) << TableOneSection(trials, m)
     << TableTwoSection(trials, stops, m) << SpeedSection(trials, m) << StopCostSection(stops, m)
     << OutcomesSection(trials, m);
  // Figures: the parameters the drawn trials flew (the sweep's first grid point).
  md << "\n## Figures (gnuplot)\n\n";
  FigureInputs fig{dir, m, trials, stops, {}, {}};
  fig.params = LoadSafetyParams(AssetPath("safety.yaml"), OverridesOf(FlownOverrides(m), "safety"));
  fig.draw_seeds = draw_seeds;
  bool ok = true;
  md << WriteFigures(fig, &ok);
  WriteFileAtomic(dir + "/report.md", md.str());
  return ok;
}

}  // namespace skystop::app
