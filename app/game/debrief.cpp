#include "app/game/debrief.h"

#include "app/figures.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/text.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace skystop::game {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

constexpr safety::Refusal kReasons[kRefusalReasons] = {safety::Refusal::kCStop, safety::Refusal::kAlwaysStop,
                                                       safety::Refusal::kPath, safety::Refusal::kAhead};

bool Held(safety::Phase p) {
  return p == safety::Phase::kAwaitNeutral || p == safety::Phase::kNeutralHold || p == safety::Phase::kRefused ||
         p == safety::Phase::kHandBack;
}

std::string Fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* f, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

/// n control steps of dt in seconds, to the nanosecond (3.288, not 3.2880000000000003).
double Steps(long n, double dt) { return std::round(static_cast<double>(n) * dt * 1e9) / 1e9; }

ordered_json Number(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

}  // namespace

const char* RefusalKey(int i) { return safety::ToString(kReasons[i]); }

const char* RefusalPlainWords(int i) {
  switch (kReasons[i]) {
    case safety::Refusal::kCStop: return "that way closed on an obstacle";
    case safety::Refusal::kAlwaysStop: return "an obstacle that way was inside the always-stop distance";
    case safety::Refusal::kPath: return "the vehicle would have clipped an obstacle that way";
    case safety::Refusal::kAhead: return "that way would have been stopped again at once";
    default: return "";
  }
}

int StopDebrief::RefusedTotal() const {
  int n = 0;
  for (int c : refused) n += c;
  return n;
}

std::string StopDebrief::Ending() const {
  if (std::isfinite(time_to_accepted_push_s)) return "control returned";
  if (std::isfinite(hold_start_s)) return "held to the end of the flight";
  return "the flight ended during the stop";
}

void DebriefRecorder::Observe(const Trial& trial) {
  d_.dt = trial.dt();
  const long k = std::lround(trial.t() / trial.dt());  // steps flown (t is step * dt)
  if (k == last_step_) return;
  last_step_ = k;
  const std::vector<StopEvent>& stops = trial.Summary().stops;
  for (size_t i = d_.stops.size(); i < stops.size(); ++i) {  // one issued at this step
    const safety::StopRecord& r = stops[i].record;
    StopDebrief s;
    s.letter = app::StopLetter(i);
    s.t_s = r.t;
    s.speed_mps = r.speed_mps;
    s.x_m = r.p_W.x();
    s.y_m = r.p_W.y();
    s.trigger = r.trigger;
    s.trigger_x_m = r.trigger_W.x();
    s.trigger_y_m = r.trigger_W.y();
    d_.stops.push_back(s);
    hold_step_ = -1;
  }
  const safety::Phase phase = trial.supervisor().phase();
  if (!d_.stops.empty()) {
    StopDebrief& s = d_.stops.back();
    if (Held(phase) && hold_step_ < 0) {
      hold_step_ = k;
      s.hold_start_s = Steps(k - 1, d_.dt);  // the supervisor's time at this step
    }
    const double since_hold = Steps(k - hold_step_, d_.dt);
    if (phase == safety::Phase::kNeutralHold && !std::isfinite(s.time_to_release_s)) s.time_to_release_s = since_hold;
    if (phase == safety::Phase::kRefused && last_phase_ != safety::Phase::kRefused) {
      const safety::Refusal why = trial.supervisor().LastHandBack().reason;
      for (int i = 0; i < kRefusalReasons; ++i)
        if (kReasons[i] == why) ++s.refused[static_cast<size_t>(i)];
    }
    if (phase == safety::Phase::kHandBack && hold_step_ >= 0 && !std::isfinite(s.time_to_accepted_push_s))
      s.time_to_accepted_push_s = since_hold;
  }
  last_phase_ = phase;
}

std::string DebriefJson(const Debrief& d) {
  ordered_json j;
  j["format"] = "skystop-debrief/1";
  j["dt"] = d.dt;
  ordered_json stops = ordered_json::array();
  for (const StopDebrief& s : d.stops) {
    ordered_json o;
    o["stop"] = s.letter;
    o["t_s"] = Number(s.t_s);
    o["speed_mps"] = Number(s.speed_mps);
    o["x_m"] = Number(s.x_m);
    o["y_m"] = Number(s.y_m);
    o["trigger"] = s.trigger;
    o["trigger_x_m"] = Number(s.trigger_x_m);
    o["trigger_y_m"] = Number(s.trigger_y_m);
    o["hold_start_s"] = Number(s.hold_start_s);
    o["time_to_release_s"] = Number(s.time_to_release_s);
    o["time_to_accepted_push_s"] = Number(s.time_to_accepted_push_s);
    o["refused_pushes"] = s.RefusedTotal();
    ordered_json by = ordered_json::object();
    for (int i = 0; i < kRefusalReasons; ++i) by[RefusalKey(i)] = s.refused[static_cast<size_t>(i)];
    o["refused"] = by;
    ordered_json words = ordered_json::array();
    for (int i = 0; i < kRefusalReasons; ++i)
      if (s.refused[static_cast<size_t>(i)] > 0)
        words.push_back(std::to_string(s.refused[static_cast<size_t>(i)]) + " x " + RefusalPlainWords(i));
    o["refused_words"] = words;
    o["ended"] = s.Ending();
    stops.push_back(o);
  }
  j["stops"] = stops;
  return j.dump(2) + "\n";
}

namespace {

/// The strict reader's field checks, each naming "PATH: field 'NAME'".
struct Fields {
  const std::string& path;
  [[noreturn]] void Bad(const std::string& name, const std::string& expected, const json* got) const {
    throw InputError(path + ": field '" + name + "': expected " + expected +
                     (got ? ", got " + EscapeForTerminal(got->dump()) : std::string(", but it is missing")));
  }
  const json& At(const json& o, const std::string& key, const std::string& name, const std::string& expected) const {
    if (!o.contains(key)) Bad(name, expected, nullptr);
    return o.at(key);
  }
  /// A finite number >= lo, or null when nullable (NaN).
  double Num(const json& o, const std::string& key, const std::string& name, const std::string& expected, double lo,
             bool nullable) const {
    const json& v = At(o, key, name, expected);
    if (nullable && v.is_null()) return StopDebrief::kNaN;
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo) Bad(name, expected, &v);
    return v.get<double>();
  }
  double Coord(const json& o, const std::string& key, const std::string& name) const {
    const json& v = At(o, key, name, "a coordinate in m or null");
    if (v.is_null()) return StopDebrief::kNaN;
    if (!v.is_number() || !std::isfinite(v.get<double>())) Bad(name, "a coordinate in m or null", &v);
    return v.get<double>();
  }
  int Count(const json& o, const std::string& key, const std::string& name) const {
    const json& v = At(o, key, name, "a count >= 0");
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1000000000) Bad(name, "a count >= 0", &v);
    return static_cast<int>(v.get<long long>());
  }
};

}  // namespace

Debrief ReadDebrief(const std::string& path) {
  const std::string text = ReadInputFile(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(path + ": corrupt or truncated JSON (" + std::string(e.what()) + ")");
  }
  const Fields f{path};
  if (!j.is_object()) throw InputError(path + ": expected a JSON object");
  const json& format = f.At(j, "format", "format", "\"skystop-debrief/1\"");
  if (format != "skystop-debrief/1") f.Bad("format", "\"skystop-debrief/1\"", &format);
  Debrief d;
  d.dt = f.Num(j, "dt", "dt", "a control step in (0, 0.1] s", 0, false);
  if (!(d.dt > 0 && d.dt <= 0.1)) f.Bad("dt", "a control step in (0, 0.1] s", &j.at("dt"));
  const json& stops = f.At(j, "stops", "stops", "a list of stops");
  if (!stops.is_array()) f.Bad("stops", "a list of stops", &stops);
  for (size_t i = 0; i < stops.size(); ++i) {
    const json& o = stops[i];
    const std::string p = "stops[" + std::to_string(i) + "].";
    if (!o.is_object()) f.Bad("stops[" + std::to_string(i) + "]", "an object", &o);
    StopDebrief s;
    const json& letter = f.At(o, "stop", p + "stop", "the letter " + app::StopLetter(i));
    if (letter != app::StopLetter(i)) f.Bad(p + "stop", "the letter " + app::StopLetter(i), &letter);
    s.letter = app::StopLetter(i);
    s.t_s = f.Num(o, "t_s", p + "t_s", "seconds >= 0", 0, false);
    s.speed_mps = f.Num(o, "speed_mps", p + "speed_mps", "a speed >= 0 m/s", 0, false);
    s.x_m = f.Coord(o, "x_m", p + "x_m");
    s.y_m = f.Coord(o, "y_m", p + "y_m");
    const json& trig = f.At(o, "trigger", p + "trigger", "c_stop, always_stop or path");
    if (!trig.is_string() || (trig != "c_stop" && trig != "always_stop" && trig != "path"))
      f.Bad(p + "trigger", "c_stop, always_stop or path", &trig);
    s.trigger = trig.get<std::string>();
    s.trigger_x_m = f.Coord(o, "trigger_x_m", p + "trigger_x_m");
    s.trigger_y_m = f.Coord(o, "trigger_y_m", p + "trigger_y_m");
    s.hold_start_s = f.Num(o, "hold_start_s", p + "hold_start_s", "seconds >= t_s or null", s.t_s - 1e-6, true);
    s.time_to_release_s = f.Num(o, "time_to_release_s", p + "time_to_release_s", "seconds >= 0 or null", 0, true);
    s.time_to_accepted_push_s =
        f.Num(o, "time_to_accepted_push_s", p + "time_to_accepted_push_s", "seconds >= 0 or null", 0, true);
    if (!std::isfinite(s.hold_start_s) && std::isfinite(s.time_to_release_s))
      f.Bad(p + "time_to_release_s", "null when hold_start_s is null (no hold)", &o.at("time_to_release_s"));
    if (std::isfinite(s.time_to_accepted_push_s) &&
        !(std::isfinite(s.time_to_release_s) && s.time_to_accepted_push_s >= s.time_to_release_s))
      f.Bad(p + "time_to_accepted_push_s", "null, or seconds >= time_to_release_s (a push is accepted after the release)",
            &o.at("time_to_accepted_push_s"));
    const json& by = f.At(o, "refused", p + "refused", "an object of counts per reason");
    if (!by.is_object()) f.Bad(p + "refused", "an object of counts per reason", &by);
    for (auto it = by.begin(); it != by.end(); ++it) {
      bool known = false;
      for (int r = 0; r < kRefusalReasons; ++r) known = known || it.key() == RefusalKey(r);
      if (!known) f.Bad(p + "refused." + EscapeForTerminal(it.key()), "one of c_stop, always_stop, path, ahead", &it.value());
    }
    for (int r = 0; r < kRefusalReasons; ++r)
      s.refused[static_cast<size_t>(r)] = f.Count(by, RefusalKey(r), p + "refused." + RefusalKey(r));
    const int total = f.Count(o, "refused_pushes", p + "refused_pushes");
    if (total != s.RefusedTotal())
      f.Bad(p + "refused_pushes", "the sum of 'refused' (" + std::to_string(s.RefusedTotal()) + ")", &o.at("refused_pushes"));
    const json& ended = f.At(o, "ended", p + "ended", "\"" + s.Ending() + "\"");
    if (ended != s.Ending()) f.Bad(p + "ended", "\"" + s.Ending() + "\" (from the times)", &ended);
    d.stops.push_back(s);
  }
  return d;
}

std::string CompareDebriefs(const Debrief& a, const Debrief& b) {
  if (a.stops.size() != b.stops.size())
    return Fmt("stops: recorded %zu, replayed %zu", a.stops.size(), b.stops.size());
  auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  for (size_t i = 0; i < a.stops.size(); ++i) {
    const StopDebrief &x = a.stops[i], &y = b.stops[i];
    const std::pair<const char*, std::pair<double, double>> fields[] = {
        {"t_s", {x.t_s, y.t_s}},
        {"speed_mps", {x.speed_mps, y.speed_mps}},
        {"hold_start_s", {x.hold_start_s, y.hold_start_s}},
        {"time_to_release_s", {x.time_to_release_s, y.time_to_release_s}},
        {"time_to_accepted_push_s", {x.time_to_accepted_push_s, y.time_to_accepted_push_s}}};
    for (const auto& [name, v] : fields)
      if (!same(v.first, v.second))
        return Fmt("stop %s %s recorded %.17g, replayed %.17g", x.letter.c_str(), name, v.first, v.second);
    for (int r = 0; r < kRefusalReasons; ++r)
      if (x.refused[static_cast<size_t>(r)] != y.refused[static_cast<size_t>(r)])
        return Fmt("stop %s refused.%s recorded %d, replayed %d", x.letter.c_str(), RefusalKey(r),
                   x.refused[static_cast<size_t>(r)], y.refused[static_cast<size_t>(r)]);
  }
  return "";
}

std::string RefusalSummary(const StopDebrief& s) {
  if (s.RefusedTotal() == 0) return "";
  std::string out = Fmt("%d refused:", s.RefusedTotal());
  bool first = true;
  for (int r = 0; r < kRefusalReasons; ++r) {
    const int n = s.refused[static_cast<size_t>(r)];
    if (n == 0) continue;
    out += Fmt("%s %d %s", first ? "" : ",", n, RefusalPlainWords(r));
    first = false;
  }
  return out;
}

std::vector<std::string> DebriefLines(const Debrief& d, size_t max_stops) {
  std::vector<std::string> lines;
  if (d.stops.empty()) {
    lines.push_back("DEBRIEF: no safety stop in this flight");
    return lines;
  }
  lines.push_back(Fmt("DEBRIEF: %zu safety stop%s (lettered on debrief.png)", d.stops.size(), d.stops.size() == 1 ? "" : "s"));
  for (size_t i = 0; i < d.stops.size() && i < max_stops; ++i) {
    const StopDebrief& s = d.stops[i];
    std::string l = Fmt("  %s  at %.1f s, %.2f m/s: ", s.letter.c_str(), s.t_s, s.speed_mps);
    if (!std::isfinite(s.hold_start_s)) l += "the flight ended during the stop";
    else if (!std::isfinite(s.time_to_release_s)) l += "sticks never let go";
    else {
      l += Fmt("let go after %.2f s, ", s.time_to_release_s);
      l += std::isfinite(s.time_to_accepted_push_s) ? Fmt("control back after %.2f s", s.time_to_accepted_push_s)
                                                    : std::string("no push accepted");
    }
    const std::string refused = RefusalSummary(s);
    if (!refused.empty()) l += "; " + refused;
    lines.push_back(l);
  }
  if (d.stops.size() > max_stops) lines.push_back(Fmt("  ... %zu more in debrief.json", d.stops.size() - max_stops));
  return lines;
}

std::string WriteDebriefFigure(const std::string& png_path, const Debrief& d, const DebriefFigureInputs& in) {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/skystop-debrief-XXXXXX";
  if (!::mkdtemp(tmpl.data())) return "no temporary directory for the figure";
  struct Remove {
    std::string dir;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } remove{tmpl};
  const std::string pd = tmpl;
  std::string circles, boxes;
  app::ObstacleOutlines(*in.world, &circles, &boxes);
  WriteFileAtomic(pd + "/circles.dat", circles);
  WriteFileAtomic(pd + "/boxes.dat", boxes);
  app::TrackDrawing td;
  td.name = "debrief";
  td.data_prefix = pd + "/debrief";
  td.title = app::GnuplotText(in.label);
  td.circles_file = pd + "/circles.dat";
  td.boxes_file = pd + "/boxes.dat";
  td.tracks.emplace_back(in.mode, in.state_csv);
  td.lettered_mode = in.mode;
  for (const StopDebrief& s : d.stops)
    td.stops[in.mode].push_back({s.letter, s.trigger, s.t_s, s.x_m, s.y_m, StopDebrief::kNaN, s.trigger_x_m, s.trigger_y_m});
  if (in.collided) td.collided[in.mode] = in.collided_with;
  const app::Figure fig = app::DrawTrack(td);
  if (fig.body.empty()) return "no track to draw";
  WriteFileAtomic(pd + "/debrief.gp", app::FigureScript(pd, {fig}, true));
  const std::string cmd = "gnuplot " + app::ShellQuote(pd + "/debrief.gp") + " > /dev/null 2> " +
                          app::ShellQuote(pd + "/gnuplot.log");
  if (std::system(cmd.c_str()) != 0 || !fs::exists(pd + "/debrief.png")) {
    std::string log = fs::exists(pd + "/gnuplot.log") ? ReadInputFile(pd + "/gnuplot.log") : "";
    if (const size_t nl = log.find('\n'); nl != std::string::npos) log.resize(nl);
    return "gnuplot failed" + (log.empty() ? std::string(" (is it installed?)") : ": " + EscapeForTerminal(log));
  }
  WriteFileAtomic(png_path, ReadInputFile(pd + "/debrief.png"));
  return "";
}

}  // namespace skystop::game
