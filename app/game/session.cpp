#include "app/game/session.h"

#include "engine/number.h"
#include "engine/text.h"

#include <sys/stat.h>

#include "app/output.h"
#include "engine/assets.h"
#include "engine/columns.h"
#include "engine/csv.h"
#include "engine/errors.h"
#include "engine/version.h"
#include "engine/world.h"
#include "engine/param_table.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace skystop::game {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string AssetFile(const std::string& name) { return AssetPath(name); }

std::string ReadAll(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open (missing from the session?)");
  return ReadInputFile(path);
}

int LineOf(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(byte), '\n'));
}

json ParseJsonFile(const std::string& path, std::string* text) {
  *text = ReadAll(path);
  try {
    return json::parse(*text);
  } catch (const json::parse_error& e) {
    throw InputError(path + ":" + std::to_string(LineOf(*text, e.byte > 0 ? e.byte - 1 : 0)) +
                     ": corrupt or truncated JSON (" + e.what() + ")");
  } catch (const json::exception& e) {  // e.g. a number out of range: 1e44444444 (fuzzer)
    throw InputError(path + ": expected JSON with representable values (" + std::string(e.what()) + ")");
  }
}

/// The line on which `key` first appears (for messages), or 1.
int KeyLine(const std::string& text, const std::string& key) {
  const size_t p = text.find("\"" + key + "\"");
  return p == std::string::npos ? 1 : LineOf(text, p);
}

template <typename T>
T Get(const json& j, const std::string& text, const std::string& path, const char* key) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(path + ":" + std::to_string(LineOf(text, text.size())) + ": field '" + key + "' is missing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw InputError(path + ":" + std::to_string(KeyLine(text, key)) + ": field '" + key + "' has the wrong type");
  }
}

}  // namespace

const char* Version() { return skystop::Version(); }

std::string SessionsRoot() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/skystop/sessions";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : ".") + "/.local/share/skystop/sessions";
}

std::string FileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  uint64_t h = 1469598103934665603ull;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016" PRIx64, h);
  return out;
}

SessionInfo DescribeTrial(const TrialConfig& c, const std::string& world_arg,
                          const std::string& operator_name, double max_speed) {
  SessionInfo s;
  s.version = Version();
  s.operator_name = operator_name;
  s.world = world_arg;
  s.world_name = c.world.name;
  s.world_file = c.world.source;
  s.world_hash = FileHash(c.world.source);
  for (const char* f : {"vehicle.yaml", "sensor.yaml", "safety.yaml"}) s.assets.push_back({f, FileHash(AssetFile(f))});
  s.safety = MethodName(c.method);
  s.seed = c.seed;
  s.max_speed = max_speed;
  s.max_time = c.max_time > 0 ? c.max_time : c.world.max_time;
  s.dt = c.vehicle.Dt();
  for (const Override& o : c.overrides) s.overrides.push_back(o.Text());
  return s;
}

std::string WriteSession(const std::string& root, const std::string& stamp, const SessionInfo& info,
                         const std::vector<StickCommand>& inputs, const Trial& trial,
                         const std::function<void(const std::string& dir)>& extra) {
  const fs::path base = fs::path(root) / info.operator_name;
  std::error_code ec;
  fs::create_directories(base, ec);
  if (ec) throw std::runtime_error("cannot create " + base.string() + ": " + ec.message());
  const std::string name = stamp + "-" + std::to_string(info.seed);
  fs::path dir = base / name;
  for (int k = 2; fs::exists(dir); ++k) dir = base / (name + "-" + std::to_string(k));
  // Staged in a hidden directory and renamed: a session appears whole or not at all, and a
  // full disk leaves no part of one.
  app::StagingDir staging(base.string(), dir.filename().string());
  const fs::path tmp = staging.path();

  json j;
  j["format"] = info.format;
  j["skystop_version"] = info.version;
  j["operator"] = info.operator_name;
  j["world"] = info.world;
  j["world_name"] = info.world_name;
  j["world_file"] = info.world_file;
  j["world_hash"] = info.world_hash;
  json assets = json::object();
  for (const auto& a : info.assets) assets[a.first] = a.second;
  j["assets"] = assets;
  j["safety"] = info.safety;
  j["seed"] = info.seed;
  j["max_speed"] = info.max_speed;
  j["max_time"] = info.max_time;
  j["dt"] = info.dt;
  j["steps"] = info.steps;
  j["aborted"] = info.aborted;
  j["input"] = info.input;
  j["started"] = info.started;
  j["forest_density"] = info.forest_density;
  if (info.rewinds > 0) j["rewinds"] = info.rewinds;
  if (info.score >= 0) j["score"] = info.score;
  if (std::isfinite(info.progress)) j["progress"] = info.progress;
  json ov = json::object();
  for (const std::string& o : info.overrides) {
    const size_t eq = o.find('=');
    ov[o.substr(0, eq)] = json::parse(o.substr(eq + 1));
  }
  j["overrides"] = ov;
  json changes = json::array();
  for (const auto& c : info.safety_changes) changes.push_back({{"step", c.first}, {"safety", c.second}});
  j["safety_changes"] = changes;
  const std::string inputs_header = "step,forward,left,up,yaw_rate";
  // The units of the session's CSVs (an extension; the CSVs stay plain).
  j["columns"] = {{"inputs.csv", ColumnsJson(inputs_header)}, {"state.csv", ColumnsJson(TrajectoryCsvHeader())}};
  WriteFileAtomic((tmp / "session.json").string(), j.dump(2) + "\n");

  std::string csv = inputs_header + "\n";
  char row[160];
  for (size_t i = 0; i < inputs.size(); ++i) {
    const StickCommand& c = inputs[i];
    std::snprintf(row, sizeof row, "%zu,%.17g,%.17g,%.17g,%.17g\n", i, c.forward, c.left, c.up, c.yaw_rate);
    csv += row;
  }
  WriteFileAtomic((tmp / "inputs.csv").string(), csv);
  std::ostringstream st;
  WriteTrajectoryCsv(trial.Trajectory(), st);
  WriteFileAtomic((tmp / "state.csv").string(), st.str());
  WriteFileAtomic((tmp / "summary.json").string(), SummaryJson(trial.Summary(), 2) + "\n");
  if (extra) extra(tmp.string());
  staging.Publish();
  return dir.string();
}

std::string WriteDebriefFiles(const std::string& dir, const Debrief& d, const SessionInfo& info, const Trial& trial) {
  WriteFileAtomic((fs::path(dir) / "debrief.json").string(), DebriefJson(d));
  const TrialSummary& s = trial.Summary();
  DebriefFigureInputs fi;
  fi.world = &trial.world();
  fi.state_csv = (fs::path(dir) / "state.csv").string();
  fi.mode = info.safety;
  fi.collided = s.collided;
  fi.collided_with = s.collision.object;
  fi.label = "Debrief: " + info.operator_name + ", " + ArenaLabel(info) + ", safety " + ModesFlown(info) + ", " +
             s.outcome + " after " + std::to_string(static_cast<int>(std::lround(s.time_s))) +
             " s: the flight from above, the stops lettered";
  return WriteDebriefFigure((fs::path(dir) / "debrief.png").string(), d, fi);
}

namespace {

void ReadOverrides(const json& j, const std::string& text, const std::string& sp, SessionInfo* info) {
  SessionInfo& i = *info;
  if (j.contains("overrides")) {  // optional: sessions recorded before --set had none
    const std::string where = sp + ":" + std::to_string(KeyLine(text, "overrides")) + ": field 'overrides'";
    const json& ov = j["overrides"];
    if (!ov.is_object()) throw InputError(where + ": expected an object of \"SECTION.KEY\": value");
    std::vector<std::string> args;
    for (auto it = ov.begin(); it != ov.end(); ++it) args.push_back(it.key() + "=" + it.value().dump());
    try {
      for (const Override& o : ParseOverrides(args, "overrides:", true)) i.overrides.push_back(o.Text());
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
  }
}

void ReadSafetyChanges(const json& j, const std::string& text, const std::string& sp, SessionInfo* info) {
  SessionInfo& i = *info;
  if (j.contains("safety_changes")) {  // optional: sessions recorded before the toggle had none
    const std::string where = sp + ":" + std::to_string(KeyLine(text, "safety_changes")) + ": field 'safety_changes'";
    const json& ch = j["safety_changes"];
    if (!ch.is_array()) throw InputError(where + ": expected a list of {step, safety}");
    long last = 0;
    for (const json& c : ch) {
      safety::Method m;
      if (!c.is_object() || !c.contains("step") || !c["step"].is_number_integer() || !c.contains("safety") ||
          !c["safety"].is_string())
        throw InputError(where + ": expected entries {\"step\": integer, \"safety\": off|on|brake|limiter}, got " +
                         c.dump());
      const long k = c["step"].get<long>();
      if (k < last || k > i.steps)
        throw InputError(where + ": step " + std::to_string(k) + " out of order or beyond the " +
                         std::to_string(i.steps) + " steps flown");
      if (!ParseMethod(c["safety"].get<std::string>(), &m))
        throw InputError(where + ": expected safety off, on, brake or limiter, got '" + c["safety"].get<std::string>() + "'");
      i.safety_changes.emplace_back(k, c["safety"].get<std::string>());
      last = k;
    }
  }

}

// The stored value of `key`, checked as the flag or file it came from was: "PATH:LINE: field
// 'KEY': expected WHAT, got V".
[[noreturn]] void BadField(const json& j, const std::string& text, const std::string& sp, const char* key,
                           const std::string& what) {
  throw InputError(sp + ":" + std::to_string(KeyLine(text, key)) + ": field '" + key + "': expected " + what + ", got " +
                   EscapeForTerminal(j.at(key).dump()));
}

double FiniteField(const json& j, const std::string& text, const std::string& sp, const char* key, double lo_open,
                   double hi, const std::string& what) {
  const double v = Get<double>(j, text, sp, key);
  if (!j.at(key).is_number() || !std::isfinite(v) || !(v > lo_open) || !(v <= hi)) BadField(j, text, sp, key, what);
  return v;
}

/// The fields that fly the replay (seed, speeds, times, the step), as strictly as --seed,
/// --max-speed and a world's max_time are read: seed -1, 1.5 or 1e30 and dt <= 0 replayed.
void ReadFlightFields(const json& j, const std::string& text, const std::string& sp, SessionInfo* info) {
  Get<json>(j, text, sp, "seed");
  const json& seed = j.at("seed");
  if (!(seed.is_number_unsigned() && seed.get<uint64_t>() <= 9223372036854775807ull) &&
      !(seed.is_number_integer() && seed.get<long long>() >= 0))
    BadField(j, text, sp, "seed", "an integer seed in [0, 2^63)");
  info->seed = seed.get<uint64_t>();
  info->max_speed = FiniteField(j, text, sp, "max_speed", 0, 10, "a speed in (0, 10] m/s");
  info->max_time = FiniteField(j, text, sp, "max_time", -1e-300, kMaxFlightTime, "seconds in [0, 3600]");
  if (info->max_time < 0) BadField(j, text, sp, "max_time", "seconds in [0, 3600]");
  info->dt = FiniteField(j, text, sp, "dt", 0, 0.1, "a physics step in (0, 0.1] s");
  Get<json>(j, text, sp, "steps");
  if (!j.at("steps").is_number_integer()) BadField(j, text, sp, "steps", "an integer number of steps");
  info->steps = Get<long>(j, text, sp, "steps");
}

/// session.json's required fields and the optional ones older sessions lack.
SessionInfo ReadSessionInfo(const json& j, const std::string& text, const std::string& sp) {
  SessionInfo info;
  SessionInfo& i = info;
  i.format = Get<std::string>(j, text, sp, "format");
  if (i.format != "skystop-session/1")
    throw InputError(sp + ":" + std::to_string(KeyLine(text, "format")) + ": unknown format '" + i.format + "'");
  i.version = Get<std::string>(j, text, sp, "skystop_version");
  i.operator_name = Get<std::string>(j, text, sp, "operator");
  i.world = Get<std::string>(j, text, sp, "world");
  i.world_name = Get<std::string>(j, text, sp, "world_name");
  i.world_file = Get<std::string>(j, text, sp, "world_file");
  i.world_hash = Get<std::string>(j, text, sp, "world_hash");
  const json assets = Get<json>(j, text, sp, "assets");
  if (assets.is_object())
    for (auto it = assets.begin(); it != assets.end(); ++it)
      if (it.value().is_string()) i.assets.push_back({it.key(), it.value().get<std::string>()});
  i.safety = Get<std::string>(j, text, sp, "safety");
  ReadFlightFields(j, text, sp, &i);
  i.aborted = Get<bool>(j, text, sp, "aborted");
  i.input = Get<std::string>(j, text, sp, "input");
  i.started = Get<std::string>(j, text, sp, "started");
  if (j.contains("rewinds")) {  // optional: only flights that were rewound have it
    i.rewinds = Get<int>(j, text, sp, "rewinds");
    if (i.rewinds < 0) throw InputError(sp + ":" + std::to_string(KeyLine(text, "rewinds")) + ": field 'rewinds' is negative");
  }
  if (i.steps < 0) throw InputError(sp + ":" + std::to_string(KeyLine(text, "steps")) + ": field 'steps' is negative");
  if (j.contains("score")) {  // optional: older sessions were not scored
    i.score = Get<long>(j, text, sp, "score");
    if (i.score < 0) throw InputError(sp + ":" + std::to_string(KeyLine(text, "score")) + ": field 'score' is negative");
  }
  if (j.contains("progress")) {
    i.progress = Get<double>(j, text, sp, "progress");
    if (!(i.progress >= 0 && i.progress <= 1))
      throw InputError(sp + ":" + std::to_string(KeyLine(text, "progress")) + ": field 'progress': expected a fraction in [0, 1]");
  }
  if (j.contains("forest_density")) {  // optional: older sessions flew the file's density
    i.forest_density = Get<double>(j, text, sp, "forest_density");
    if (!(i.forest_density >= 0.25 && i.forest_density <= 2.0))
      throw InputError(sp + ":" + std::to_string(KeyLine(text, "forest_density")) +
                       ": field 'forest_density': expected a scale in [0.25, 2]");
  }
  ReadOverrides(j, text, sp, &i);
  ReadSafetyChanges(j, text, sp, &i);
  return info;
}

/// The summary's fields the session list shows (the whole text is kept for the replay).
void ReadSummary(const std::string& mp, Session* session) {
  Session& s = *session;
  const json m = ParseJsonFile(mp, &s.summary_json);
  s.outcome = Get<std::string>(m, s.summary_json, mp, "outcome");
  s.time_s = Get<double>(m, s.summary_json, mp, "time_s");
  s.mean_speed_mps = Get<double>(m, s.summary_json, mp, "mean_speed_mps");
  s.collided = Get<bool>(m, s.summary_json, mp, "collided");
  s.stops = Get<int>(m, s.summary_json, mp, "stops_issued");
  if (m.contains("min_obstacle_distance_m") && m["min_obstacle_distance_m"].is_number())
    s.min_obstacle_distance_m = m["min_obstacle_distance_m"].get<double>();
  else
    s.min_obstacle_distance_m = std::numeric_limits<double>::quiet_NaN();

}

/// inputs.csv: one stick command per step, exactly `steps` of them (the one CSV reader).
std::vector<StickCommand> ReadInputs(const std::string& ip, long steps) {
  const CsvTable t = ParseCsv(ReadAll(ip), ip);
  if (t.header != std::vector<std::string>{"step", "forward", "left", "up", "yaw_rate"})
    throw InputError(ip + ":1: expected the header 'step,forward,left,up,yaw_rate'");
  std::vector<StickCommand> inputs;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    double v[5];
    for (int k = 0; k < 5; ++k) {
      const std::string& f = t.rows[r][static_cast<size_t>(k)];
      if (!ParseDecimal(f, &v[k]))
        throw InputError(t.Where(ip, r) + ": expected 5 numbers 'step,forward,left,up,yaw_rate', got '" +
                         EscapeForTerminal(f) + "' in column '" + t.header[static_cast<size_t>(k)] + "'");
    }
    if (v[0] != static_cast<double>(inputs.size()))
      throw InputError(t.Where(ip, r) + ": expected step " + std::to_string(inputs.size()));
    inputs.push_back({v[1], v[2], v[3], v[4]});
  }
  if (static_cast<long>(inputs.size()) != steps)
    throw InputError(ip + ":" + std::to_string(t.lines.empty() ? 2 : t.lines.back() + 1) + ": truncated: " +
                     std::to_string(inputs.size()) + " rows, session.json says " + std::to_string(steps) + " steps");
  return inputs;
}

}  // namespace

Session LoadSession(const std::string& dir, bool with_inputs) {
  Session s;
  s.dir = dir;
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a session directory");
  const std::string sp = (fs::path(dir) / "session.json").string();
  std::string text;
  const json j = ParseJsonFile(sp, &text);
  if (!j.is_object()) throw InputError(sp + ":1: expected a JSON object");
  s.info = ReadSessionInfo(j, text, sp);
  ReadSummary((fs::path(dir) / "summary.json").string(), &s);
  if (with_inputs) s.inputs = ReadInputs((fs::path(dir) / "inputs.csv").string(), s.info.steps);
  const std::string dp = (fs::path(dir) / "debrief.json").string();
  if (fs::exists(dp)) {  // optional: sessions recorded before debriefs have none
    s.debrief = ReadDebrief(dp);
    s.has_debrief = true;
    if (static_cast<int>(s.debrief.stops.size()) != s.stops)
      throw InputError(dp + ": field 'stops': expected the " + std::to_string(s.stops) +
                       " stops of summary.json, got " + std::to_string(s.debrief.stops.size()));
  }
  return s;
}

std::string ArenaLabel(const SessionInfo& info) {
  if (info.forest_density == 1.0) return info.world_name;
  char dens[24];
  std::snprintf(dens, sizeof dens, " x%.2f", info.forest_density);
  return info.world_name + dens;
}

std::string ModesFlown(const SessionInfo& info) {
  // Presses at the same step (on, brake, limiter, off in one frame) are one change.
  std::vector<std::string> modes = {info.safety};
  long last_step = -1;
  for (const auto& c : info.safety_changes) {
    if (c.first == last_step && modes.size() > 1) modes.pop_back();
    if (modes.back() != c.second) modes.push_back(c.second);
    last_step = c.first;
  }
  std::string m;
  for (const std::string& x : modes) m += (m.empty() ? "" : ">") + x;
  return m;
}

std::string FindSession(const std::string& root, const std::string& id_or_dir) {
  if (fs::is_directory(id_or_dir)) return id_or_dir;
  std::vector<std::string> found;
  if (id_or_dir.find('/') == std::string::npos && fs::is_directory(root))
    for (const auto& op : fs::directory_iterator(root))
      if (op.is_directory() && fs::is_directory(op.path() / id_or_dir)) found.push_back((op.path() / id_or_dir).string());
  if (found.size() == 1) return found[0];
  if (found.empty())
    throw InputError("session '" + id_or_dir + "': no such directory, and no session of that id under " + root +
                     " (skystop sessions lists them)");
  std::string all;
  for (const std::string& f : found) all += (all.empty() ? " " : ", ") + f;
  throw InputError("session '" + id_or_dir + "': more than one operator has a session of that id; give its directory:" + all);
}

std::vector<Session> ListSessions(const std::string& root, const std::string& operator_name) {
  std::vector<Session> out;
  if (!fs::is_directory(root)) return out;
  std::vector<fs::path> ops;
  if (!operator_name.empty()) {
    if (fs::is_directory(fs::path(root) / operator_name)) ops.push_back(fs::path(root) / operator_name);
  } else {
    for (const auto& e : fs::directory_iterator(root))
      if (e.is_directory() && e.path().filename().string()[0] != '.') ops.push_back(e.path());
  }
  for (const fs::path& op : ops)
    for (const auto& e : fs::directory_iterator(op))
      if (e.is_directory() && e.path().filename().string()[0] != '.')
        out.push_back(LoadSession(e.path().string(), false));
  std::sort(out.begin(), out.end(), [](const Session& a, const Session& b) {
    const std::string ka = a.info.started + fs::path(a.dir).filename().string();
    const std::string kb = b.info.started + fs::path(b.dir).filename().string();
    return ka < kb;
  });
  return out;
}

std::unique_ptr<Trial> ReplaySession(const Session& s, std::function<void(const Trial&)> on_step,
                                     const Overrides& extra) {
  safety::Method method;
  if (!ParseMethod(s.info.safety, &method))
    throw InputError(s.dir + "/session.json: unknown safety '" + s.info.safety + "'");
  const std::string world = fs::exists(s.info.world_file) ? s.info.world_file : s.info.world;
  // The recorded overrides, then the replay's own (a what-if: they replace the same keys).
  Overrides overrides;
  for (const Override& o : ParseOverrides(s.info.overrides, "overrides:", true)) {
    bool replaced = false;
    for (const Override& e : extra) replaced = replaced || e.Name() == o.Name();
    if (!replaced) overrides.push_back(o);
  }
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  TrialConfig cfg = MakeTrialConfig(world, "player", method, s.info.seed, s.info.max_time, overrides);
  if (s.info.forest_density != 1.0) {
    WorldOptions wo;
    wo.forest_density = s.info.forest_density;
    cfg.world = LoadWorld(world, s.info.seed, wo);
  }
  cfg.vehicle.teleop.forward_speed = s.info.max_speed;
  cfg.vehicle.teleop.lateral_speed = s.info.max_speed;
  auto trial = std::make_unique<Trial>(cfg, std::make_unique<ReplayPilot>(s.inputs));
  if (on_step) on_step(*trial);
  size_t next_change = 0;
  for (long k = 0; k < s.info.steps && !trial->Done(); ++k) {
    for (; next_change < s.info.safety_changes.size() && s.info.safety_changes[next_change].first == k; ++next_change) {
      safety::Method m;
      ParseMethod(s.info.safety_changes[next_change].second, &m);  // checked by LoadSession
      trial->RequestMethod(m);
    }
    trial->Step();
    if (on_step) on_step(*trial);
  }
  if (!trial->Done()) trial->Abort("timeout");
  return trial;
}

namespace {

void StripPlanTimes(json* j) {
  if (j->contains("stops") && (*j)["stops"].is_array())
    for (json& s : (*j)["stops"]) s.erase("plan_time_us");
}

std::string FirstDiff(const json& a, const json& b, const std::string& path) {
  if (a.type() != b.type() && !(a.is_number() && b.is_number()))
    return "field " + path + " recorded " + a.dump() + ", replayed " + b.dump();
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return "field " + p + " recorded " + it.value().dump() + ", replayed (missing)";
      const std::string d = FirstDiff(it.value(), b.at(it.key()), p);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key()))
        return "field " + (path.empty() ? it.key() : path + "." + it.key()) + " recorded (missing), replayed " +
               it.value().dump();
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size())
      return "field " + path + " recorded " + std::to_string(a.size()) + " entries, replayed " + std::to_string(b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string d = FirstDiff(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a != b) return "field " + path + " recorded " + a.dump() + ", replayed " + b.dump();
  return "";
}

}  // namespace

std::string CompareSummaries(const std::string& recorded, const std::string& replayed) {
  json a = json::parse(recorded), b = json::parse(replayed);
  StripPlanTimes(&a);
  StripPlanTimes(&b);
  // Fields a newer build adds to the summary (extensions) are not in an older recording:
  // compare what was recorded.
  if (a.is_object() && b.is_object())
    for (auto it = b.begin(); it != b.end();)
      it = a.contains(it.key()) || it.key() == "safety_changes" ? std::next(it) : b.erase(it);
  return FirstDiff(a, b, "");
}

}  // namespace skystop::game
