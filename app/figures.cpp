#include "app/figures.h"

#include "app/campaign.h"
#include "app/sweep.h"
#include "engine/errors.h"
#include "engine/world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

namespace skystop::app {
namespace fs = std::filesystem;

bool ParseTrackName(const std::string& name, std::string* world, long long* seed, std::string* mode) {
  const std::string suffix = "-traj.csv";
  if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  const std::string stem = name.substr(0, name.size() - suffix.size());  // W-S-M
  const size_t m = stem.rfind('-');
  if (m == std::string::npos || m == 0) return false;
  const size_t s = stem.rfind('-', m - 1);
  if (s == std::string::npos || s == 0) return false;
  const std::string digits = stem.substr(s + 1, m - s - 1);
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  *world = stem.substr(0, s);
  *seed = std::stoll(digits);
  *mode = stem.substr(m + 1);
  return true;
}

std::string GnuplotText(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\'') {
      out += "''";
      continue;
    }
    if (c == '_' || c == '^' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

namespace {

/// A path inside a single-quoted gnuplot string (no enhanced-text escapes: it is not text).
std::string PathText(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out;
}

std::string Num(double x, int prec = 4) { return Fixed(x, prec); }

/// The plot command of a figure, clause by clause (series with no data are left out: an
/// empty data file is a gnuplot error).
class Plot {
 public:
  void Add(const std::string& clause) { clauses_.push_back(clause); }
  bool empty() const { return clauses_.empty(); }
  std::string Text() const {
    std::string s = "plot ";
    for (size_t i = 0; i < clauses_.size(); ++i) s += (i ? ", \\\n     " : "") + clauses_[i];
    return s + "\n";
  }

 private:
  std::vector<std::string> clauses_;
};

/// The data of one series: rows of whitespace-separated values (text fields quoted).
class Series {
 public:
  Series(std::string path, std::string header) : path_(std::move(path)), text_("# " + header + "\n") {}
  void Row(const std::vector<std::string>& fields) {
    for (size_t i = 0; i < fields.size(); ++i) text_ += (i ? " " : "") + fields[i];
    text_ += "\n";
    ++rows_;
  }
  void Break() { text_ += "\n"; }  ///< a gap in a line (a new box outline)
  int rows() const { return rows_; }
  /// Writes the file; returns its quoted path for a plot clause, "" when it has no rows.
  std::string Write() const {
    if (rows_ == 0) return "";
    WriteFileAtomic(path_, text_);
    return "'" + PathText(path_) + "'";
  }

 private:
  std::string path_, text_;
  int rows_ = 0;
};

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? '\'' : c;
  return out + "\"";
}

/// Safe name of a world or parameter for a file name.
std::string Slug(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
  return out;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

bool StopsIn(const std::string& mode) { return mode == "on" || mode == "brake"; }

/// The rows of the first grid point of a sweep (all rows without one): the drawn trials,
/// the scatter's stops and the boundaries all belong to that point's parameters.
std::vector<const std::vector<std::string>*> FirstPoint(const CsvTable& t, const ExperimentMeta& m) {
  std::vector<std::pair<int, std::string>> axes;
  for (const SweepAxis& a : m.sweep) axes.push_back({t.Col(a.name), a.values.front()});
  std::vector<const std::vector<std::string>*> rows;
  for (const auto& r : t.rows) {
    bool keep = true;  // an empty cell: a trial flown once for every value of the key
    for (const auto& [c, v] : axes) keep = keep && c >= 0 && (r[c] == v || r[c].empty());
    if (keep) rows.push_back(&r);
  }
  return rows;
}

/// The style of a mode's track: no safety wide and translucent under the others, the rest
/// thin and dashed apart, so that every mode stays visible where the tracks overlap.
std::string TrackStyle(const std::string& mode) {
  if (mode == "off") return "lw 6 lc rgb '#77dd2222'";
  if (mode == "on") return "lw 2 lc rgb '#0077cc'";
  if (mode == "brake") return "lw 2 dt 2 lc rgb '#ee8800'";
  return "lw 1.5 dt 3 lc rgb '#22aa22'";
}

// ---------------------------------------------------------------- the figures

Figure ModesFigure(const FigureInputs& in, const std::string& pd) {
  const CsvTable& t = in.trials;
  const int cw = t.Col("world"), cs = t.Col("safety"), co = t.Col("outcome"), cv = t.Col("mean_speed_mps");
  Series d(pd + "/data/modes.dat", "cell success_pct speed_mean speed_sd");
  for (const std::string& w : in.meta.world_names)
    for (const std::string& mode : in.meta.modes) {
      int n = 0, k = 0;
      std::vector<double> v;
      for (const auto& r : t.rows)
        if (r[cw] == w && r[cs] == mode) {
          ++n;
          k += r[co] == "success";
          v.push_back(std::stod(r[cv]));
        }
      if (!n) continue;
      double ss = 0;
      const double mean = Mean(v);
      for (double x : v) ss += (x - mean) * (x - mean);
      d.Row({Quoted(w + "/" + mode), Num(100.0 * k / n, 2), Num(mean), Num(v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0)});
    }
  Figure f;
  f.name = "success_speed";
  f.caption = "success rate and mean speed (± sd) per world and safety mode";
  const std::string file = d.Write();
  std::ostringstream b;
  b << "set multiplot layout 1,2 title 'Success and speed per safety mode'\n"
    << "set style fill solid 0.7\nset boxwidth 0.6\nset xtics rotate by -35 noenhanced\nset yrange [0:105]\n"
    << "set ylabel 'success (%)'\n";
  if (!file.empty())
    b << "plot " << file << " using 0:2:xtic(1) with boxes lc rgb '#33aa77' notitle\n"
      << "set yrange [0:*]\nset ylabel 'mean speed (m/s)'\n"
      << "plot " << file << " using 0:3:xtic(1) with boxes lc rgb '#3377aa' notitle, '' using 0:3:4 with yerrorbars lc rgb 'black' pt 0 notitle\n";
  b << "unset multiplot\n";
  f.body = b.str();
  if (file.empty()) f.body.clear();
  return f;
}

Figure StopCostFigure(const FigureInputs& in, const std::string& pd) {
  Figure f;
  f.name = "stop_cost";
  f.caption = "where a stop's time goes, per world and mode (the table above)";
  const CsvTable& s = in.stops;
  if (s.Col("stop_s") < 0) return f;
  const int sw = s.Col("world"), ss = s.Col("safety"), st = s.Col("stop_s"), sa = s.Col("await_neutral_s"),
            sr = s.Col("recovery_s"), sf = s.Col("refused_s");
  Series d(pd + "/data/stop_cost.dat", "cell stop_s await_neutral_s recovery_s refused_s (means per stop)");
  for (const std::string& w : in.meta.world_names)
    for (const std::string& mode : in.meta.modes) {
      if (!StopsIn(mode)) continue;
      std::vector<double> c[4];
      for (const auto& r : s.rows) {
        if (r[sw] != w || r[ss] != mode) continue;
        const int cols[4] = {st, sa, sr, sf};
        for (int k = 0; k < 4; ++k) c[k].push_back(std::stod(r[cols[k]]));
      }
      if (c[0].empty()) continue;
      d.Row({Quoted(w + "/" + mode), Num(Mean(c[0])), Num(Mean(c[1])), Num(Mean(c[2])), Num(Mean(c[3]))});
    }
  const std::string file = d.Write();
  if (file.empty()) return f;
  f.body = "set title \"Where a stop's time goes (mean per stop)\"\n"
           "set style data histograms\nset style histogram rowstacked\nset style fill solid 0.8 border -1\n"
           "set boxwidth 0.6\nset ylabel 'seconds per stop'\nset yrange [0:*]\nset key outside right top\n"
           "set xtics noenhanced\n"
           "plot " + file + " using 2:xtic(1) lc rgb '#dd5522' title 'stop trajectory', "
           "'' using 3 lc rgb '#eeaa33' title 'before sticks centred', '' using 4 lc rgb '#3377aa' title 'recovery yaw', "
           "'' using 5 lc rgb '#888888' title 'refused'\n";
  return f;
}

/// The paper's stop / no-stop figure for one world: where (distance, angle) the C_stop
/// point was when a stop was issued and when none was, with the boundary C_stop = beta at
/// the world's median stop speed; floor points and the rules beside C_stop apart.
Figure ScatterFigure(const FigureInputs& in, const std::string& pd, const std::string& world) {
  // Long (89 lines) because: one figure: its data columns, then its gnuplot body in plotting order.
  Figure f;
  f.name = "stop_scatter_" + Slug(world);
  const std::string dd = pd + "/data/" + f.name;
  const CsvTable& s = in.stops;
  const int sw = s.Col("world"), ss = s.Col("safety"), sd = s.Col("obstacle_distance_m"), sa = s.Col("angle_deg"),
            sv = s.Col("speed_mps"), sg = s.Col("trigger"), sz = s.Col("trigger_z");
  Series c_stop(dd + "-c_stop.dat", "obstacle_distance_m angle_deg: stops by C_stop < beta");
  Series always(dd + "-always.dat", "obstacle_distance_m angle_deg: stops by the always-stop rule");
  Series path(dd + "-path.dat", "obstacle_distance_m angle_deg: stops by the swept-path trigger");
  Series floor_stop(dd + "-floor-stop.dat", "obstacle_distance_m angle_deg: stops on a floor point");
  std::vector<double> speeds;
  double xmax = 3.2;
  for (const auto* rp : FirstPoint(s, in.meta)) {
    const auto& r = *rp;
    if (r[sw] != world || !StopsIn(r[ss])) continue;
    speeds.push_back(std::stod(r[sv]));
    const std::vector<std::string> p = {r[sd], r[sa]};
    xmax = std::max(xmax, 1.05 * std::stod(r[sd]));
    const bool on_floor = sz >= 0 && r[sz] != "nan" && std::stod(r[sz]) < kFloorPointMaxZ;
    const std::string trig = sg >= 0 ? r[sg] : "c_stop";
    if (on_floor) floor_stop.Row(p);
    else if (trig == "always_stop") always.Row(p);
    else if (trig == "path") path.Row(p);
    else c_stop.Row(p);
  }
  // No-stop samples: every 5th monitoring row of the world's tracks under modes that stop.
  Series nostop(dd + "-nostop.dat", "c_stop_point_distance c_stop_point_angle_deg: no stop");
  Series nostop_floor(dd + "-nostop-floor.dat", "c_stop_point_distance c_stop_point_angle_deg: no stop, floor point");
  if (fs::is_directory(in.dir + "/tracks")) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(in.dir + "/tracks")) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      std::string w, mode;
      long long seed;
      if (!ParseTrackName(file.filename().string(), &w, &seed, &mode) || w != world || !StopsIn(mode)) continue;
      const CsvTable t = ReadCsv(file.string());
      const int st = t.Col("safety_state"), td = t.Col("c_stop_point_distance"), ta = t.Col("c_stop_point_angle_deg"),
                tz = t.Col("c_stop_point_z");
      for (size_t i = 0; i < t.rows.size(); i += 5) {
        const auto& r = t.rows[i];
        if (r[st] != "monitoring" || r[td] == "nan") continue;
        const bool on_floor = tz >= 0 && r[tz] != "nan" && std::stod(r[tz]) < kFloorPointMaxZ;
        (on_floor ? nostop_floor : nostop).Row({r[td], r[ta]});
      }
    }
  }
  const double v_med = Percentile(speeds, 0.5);
  const safety::SafetyParams& p = in.params;
  Series always_line(dd + "-always-line.dat", "distance angle_deg: the always-stop distance");
  const double a_max = std::acos(std::clamp(p.always_stop_min_proj, -1.0, 1.0)) * 180.0 / M_PI;
  always_line.Row({Num(p.always_stop_distance), "0"});
  always_line.Row({Num(p.always_stop_distance), Num(std::min(90.0, a_max), 2)});
  char v_text[32];
  std::snprintf(v_text, sizeof v_text, "%.2f", v_med);
  std::ostringstream b;
  b << "set title '" << GnuplotText(world) << ": where stops were issued (C_{stop} point distance and angle)'\n"
    << "set xlabel 'distance to the C_{stop} point |r| (m)'\nset ylabel 'angle between v and r (deg)'\n"
    << "set xrange [0:" << Num(xmax, 2) << "]\nset yrange [0:90]\nset key below horizontal maxcols 3 font ',9'\n"
    << "set samples 400\n";
  Plot plot;
  auto add = [&](const Series& ser, const std::string& style, const std::string& title) {
    const std::string file = ser.Write();
    if (!file.empty()) plot.Add(file + " using 1:2 " + style + " title '" + title + "'");
  };
  add(nostop, "with points pt 7 ps 0.3 lc rgb '#bbbbbb'", "no stop");
  add(nostop_floor, "with points pt 6 ps 0.3 lc rgb '#99bbdd'", "no stop, floor point");
  add(c_stop, "with points pt 7 ps 0.9 lc rgb '#dd2222'", "stop: C_{stop} < β");
  add(always, "with points pt 9 ps 1.1 lc rgb '#8833cc'", "stop: always-stop (closer than " + Num(p.always_stop_distance, 2) + " m)");
  add(path, "with points pt 5 ps 0.8 lc rgb '#ee8800'", "stop: swept path");
  add(floor_stop, "with points pt 6 ps 1.0 lw 2 lc rgb '#dd2222'", "stop on a floor point");
  if (std::isfinite(v_med)) {
    // C_stop = w1 d - w2 |v| + w3 angle = beta, solved for the angle (deg) at |v| = v_med.
    plot.Add("(" + Num(p.beta, 6) + " + " + Num(p.w2, 6) + " * " + Num(v_med, 6) + " - " + Num(p.w1, 6) +
             " * x) / " + Num(p.w3, 6) + " * 180 / pi with lines lw 2 lc rgb 'black' title 'C_{stop} = β at |v| = " +
             v_text + " m/s (median stop speed)'");
  }
  if (p.always_stop_distance > 0) add(always_line, "with lines lw 2.5 dt 3 lc rgb '#8833cc'", "always-stop distance");
  if (speeds.empty() && nostop.rows() + nostop_floor.rows() == 0) return f;
  f.body = b.str() + plot.Text();
  f.width = 1000;
  f.caption = "the paper's stop / no-stop figure for " + world +
              ": the distance and angle of the C_stop point where stops were issued (by rule; floor points "
              "apart) and, in grey, where the monitor saw no stop; the black line is C_stop = beta at the "
              "median stop speed (" + std::string(v_text) +
              " m/s): below and left of it a point stops at that speed (faster stops lie further right)";
  return f;
}

/// The extent of a top-down figure (m).
struct Extent {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  void Add(double x, double y, double r = 0) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x - r), x1 = std::max(x1, x + r), y0 = std::min(y0, y - r), y1 = std::max(y1, y + r);
  }
  bool valid() const { return x1 > x0 && y1 > y0; }
};

/// Copies a comma-separated data file (x,y[,radius] rows) with its commas as spaces, adding
/// its points to `extent`; returns the copy's quoted path, "" when the source is absent or
/// holds no data.
std::string WhitespaceCopy(const std::string& from, const std::string& to, Extent* extent) {
  if (!fs::exists(from)) return "";
  std::string text = ReadInputFile(from);
  bool data = false;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    data = true;
    double v[3] = {NAN, NAN, 0};
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream f(line);
    f >> v[0] >> v[1] >> v[2];
    extent->Add(v[0], v[1], std::isfinite(v[2]) ? v[2] : 0);
  }
  if (!data) return "";
  std::replace(text.begin(), text.end(), ',', ' ');
  WriteFileAtomic(to, text);
  return "'" + PathText(to) + "'";
}

/// One drawn trial: where its files are, its stops per mode (first grid point) in time
/// order and lettered, and the modes under which it collided, with the object hit.
struct DrawnTrial {
  std::string world, base, tag, dd, label;  ///< base: tracks/W-S; dd: plots/data/<tag>
  long long seed = 0, trial = 0;
  std::map<std::string, std::vector<DrawnStop>> stops;
  std::map<std::string, std::string> collided;
};

DrawnTrial LoadTrial(const FigureInputs& in, const std::string& pd, const std::string& world, long long seed) {
  DrawnTrial d;
  d.world = world;
  d.seed = seed;
  d.trial = seed - in.meta.seed + 1;
  d.base = in.dir + "/tracks/" + world + "-" + std::to_string(seed);
  d.tag = Slug(world) + "_trial" + std::to_string(d.trial);
  d.dd = pd + "/data/" + d.tag;
  d.label = GnuplotText(world) + ", trial " + std::to_string(d.trial) + " (seed " + std::to_string(seed) + ")";
  const CsvTable& s = in.stops;
  const int sw = s.Col("world"), ss = s.Col("safety"), sd = s.Col("seed"), st = s.Col("t"), sx = s.Col("x"),
            sy = s.Col("y"), sc = s.Col("c_stop"), sg = s.Col("trigger"), tx = s.Col("trigger_x"), ty = s.Col("trigger_y");
  auto number = [](const std::vector<std::string>& r, int c) { return c >= 0 && r[c] != "nan" ? std::stod(r[c]) : NAN; };
  for (const auto* rp : FirstPoint(s, in.meta)) {
    const auto& r = *rp;
    if (r[sw] != world || r[sd] != std::to_string(seed)) continue;
    DrawnStop stop;
    stop.t = std::stod(r[st]);
    stop.x = number(r, sx);
    stop.y = number(r, sy);
    stop.c_stop = std::stod(r[sc]);
    stop.trigger = sg >= 0 ? r[sg] : "c_stop";
    stop.tx = number(r, tx);
    stop.ty = number(r, ty);
    d.stops[r[ss]].push_back(stop);
  }
  for (auto& [mode, v] : d.stops) {
    std::sort(v.begin(), v.end(), [](const DrawnStop& a, const DrawnStop& b) { return a.t < b.t; });
    for (size_t i = 0; i < v.size(); ++i) v[i].letter = StopLetter(i);
  }
  const CsvTable& t = in.trials;
  const int cw = t.Col("world"), cs = t.Col("safety"), cd = t.Col("seed"), ck = t.Col("collided"),
            cb = t.Col("collision_object");
  for (const auto* rp : FirstPoint(t, in.meta)) {
    const auto& r = *rp;
    if (r[cw] == world && r[cd] == std::to_string(seed) && r[ck] == "true") d.collided[r[cs]] = cb >= 0 ? r[cb] : "";
  }
  return d;
}

/// The trial from above, as the shared DrawTrack draws it from the trial's tracks/ files.
/// Empty body when the trial has no track.
Figure TrackFigure(const FigureInputs& in, const DrawnTrial& d) {
  TrackDrawing td;
  td.name = "track_" + d.tag;
  td.data_prefix = d.dd;
  td.title = "Top-down track, " + d.label + ": every mode, the stops and what they stopped for";
  td.circles_file = d.base + "-circles.dat";
  td.boxes_file = d.base + "-boxes.dat";
  td.queried_file = d.base + "-on-queried.csv";
  for (const std::string& mode : in.meta.modes) td.tracks.emplace_back(mode, d.base + "-" + mode + "-traj.csv");
  td.stops = d.stops;
  td.collided = d.collided;
  Figure track = DrawTrack(td);
  track.caption = "trial " + std::to_string(d.trial) + " of " + d.world +
                  " from above under every mode (no safety wide and translucent, so overlapping tracks stay visible), "
                  "with the obstacles, the points the monitor queried, the paper's method's stops lettered A, B, "
                  "C (a line to the point each stopped for), the brake baseline's stops, and collisions";
  return track;
}

/// C_stop over time under the first mode that stops (the paper's method when flown), against
/// beta, the stops lettered as on the track and split by the rule that fired, the time
/// stopping or held shaded. Empty body when no such track exists.
Figure CStopFigure(const FigureInputs& in, const DrawnTrial& d) {
  Figure f;
  f.name = "cstop_" + d.tag;
  f.width = 1100;
  std::string mode;
  for (const std::string& m : in.meta.modes)
    if (StopsIn(m) && fs::exists(d.base + "-" + m + "-traj.csv") && (mode.empty() || m == "on")) mode = m;
  if (mode.empty()) return f;
  const CsvTable traj = ReadCsv(d.base + "-" + mode + "-traj.csv");
  const int tt = traj.Col("t"), st = traj.Col("safety_state"), cm = traj.Col("c_stop_min");
  if (traj.rows.empty() || tt < 0 || cm < 0 || st < 0) return f;
  Series line(d.dd + "-" + mode + "-cstop.dat", "t c_stop_min");
  std::vector<std::pair<double, double>> held;  // spans not under the pilot's control
  double held_from = NAN;
  for (const auto& r : traj.rows) {
    line.Row({r[tt], r[cm] == "nan" ? "NaN" : r[cm]});
    const bool free = r[st] == "monitoring";
    if (!free && !std::isfinite(held_from)) held_from = std::stod(r[tt]);
    if (free && std::isfinite(held_from)) held.push_back({held_from, std::stod(r[tt])}), held_from = NAN;
  }
  if (std::isfinite(held_from)) held.push_back({held_from, std::stod(traj.rows.back()[tt])});
  Series by_cstop(d.dd + "-cstop-stops.dat", "t c_stop letter: stops by C_stop < beta");
  Series by_rule(d.dd + "-cstop-rule.dat", "t c_stop letter: stops by the always-stop rule or the swept path");
  double ymax = 3;
  auto it = d.stops.find(mode);
  if (it != d.stops.end())
    for (const DrawnStop& s : it->second) {
      const double c = std::isfinite(s.c_stop) ? s.c_stop : in.params.beta;
      ymax = std::max(ymax, c + 0.5);
      (s.trigger == "c_stop" ? by_cstop : by_rule).Row({Num(s.t, 3), Num(c), Quoted(s.letter)});
    }
  std::ostringstream b;
  b << "set title 'C_{stop} over time, " << d.label << ", safety " << mode << "'\n"
    << "set xlabel 't (s)'\nset ylabel 'C_{stop} (least over the points ahead)'\nset yrange [-1:" << Num(ymax, 1) << "]\n"
    << "set key below horizontal font ',9'\n";
  for (const auto& [a, z] : held)
    b << "set object rect from " << Num(a, 3) << ", graph 0 to " << Num(z, 3)
      << ", graph 1 fc rgb '#e8e8e8' fs solid 1.0 noborder behind\n";
  Plot cp;
  cp.Add(line.Write() + " using 1:2 with lines lc rgb '#0077cc' title 'C_{stop} (least)'");
  cp.Add(Num(in.params.beta, 6) + " with lines dt 2 lw 2 lc rgb '#dd2222' title 'β = " + Num(in.params.beta, 3) + "'");
  // The shaded spans' legend entry: an empty box series drawn off the chart.
  if (!held.empty()) cp.Add("NaN with boxes fs solid 1.0 lc rgb '#e8e8e8' title 'stopping or held'");
  const std::string f1 = by_cstop.Write(), f2 = by_rule.Write();
  if (!f1.empty()) {
    cp.Add(f1 + " using 1:2 with points pt 7 ps 1.2 lc rgb 'black' title 'stop: C_{stop} < β'");
    cp.Add(f1 + " using 1:2:3 with labels offset 0,1.0 font ',10' notitle");
  }
  if (!f2.empty()) {
    cp.Add(f2 + " using 1:2 with points pt 9 ps 1.4 lc rgb '#8833cc' title 'stop by the always-stop rule or the "
                "swept path (its C_{stop} may be above β)'");
    cp.Add(f2 + " using 1:2:3 with labels offset 0,1.0 font ',10' tc rgb '#8833cc' notitle");
  }
  f.body = b.str() + cp.Text();
  f.caption = "C_stop over time in the same trial (safety " + mode +
              ") against beta, the stops lettered as on the track, the time stopping or held shaded; a "
              "stop above beta was issued by the always-stop rule or the swept-path trigger";
  return f;
}

/// A sweep figure's columns per value: n, then success and collisions (% of trials, with
/// the 95 % Wilson interval) and mean speed and stops per trial (with the 95 % t interval of
/// the mean), each as value, low, high; NaN where there is no figure.
std::vector<std::string> SweepStats(const CsvTable& t, const std::vector<const std::vector<std::string>*>& rows) {
  const int co = t.Col("outcome"), cv = t.Col("mean_speed_mps"), cn = t.Col("stops_issued"), ck = t.Col("collided");
  const int n = static_cast<int>(rows.size());
  std::vector<std::string> out = {std::to_string(n)};
  if (n == 0) {
    out.insert(out.end(), 12, "NaN");
    return out;
  }
  int k = 0, c = 0;
  std::vector<double> speed, stops;
  for (const auto* r : rows) {
    k += (*r)[co] == "success";
    c += (*r)[ck] == "true";
    speed.push_back(std::stod((*r)[cv]));
    stops.push_back(std::stod((*r)[cn]));
  }
  auto num = [](double x) { return std::isfinite(x) ? Num(x) : std::string("NaN"); };
  for (int hits : {k, c}) {
    double lo, hi;
    Wilson95(hits, n, &lo, &hi);
    out.insert(out.end(), {Num(100.0 * hits / n, 2), Num(100 * lo, 2), Num(100 * hi, 2)});
  }
  for (const std::vector<double>* v : {&speed, &stops}) {
    double lo, hi;
    MeanInterval95(*v, &lo, &hi);
    // Neither can be negative (and gnuplot leaves a bar below a fixed 0 out of the autoscale).
    out.insert(out.end(), {Num(Mean(*v)), num(std::isfinite(lo) ? std::max(0.0, lo) : lo), num(hi)});
  }
  return out;
}

/// The plot clauses of one world/mode series of a sweep figure's panel q (0 success, 1
/// collisions, 2 speed, 3 stops): points with their 95 % intervals as error bars, or, for a
/// mode that does not read the key (flown once), one dashed line over its interval as a band.
void AddSweepSeries(const std::string& file, int q, int lt, bool reads, const std::string& title, Plot* p) {
  const std::string y = std::to_string(3 + 3 * q), lo = std::to_string(4 + 3 * q), hi = std::to_string(5 + 3 * q);
  const std::string style = " lt " + std::to_string(lt);
  if (reads) {
    p->Add(file + " using 1:" + y + " with linespoints lw 2" + style + " title '" + PathText(title) + "'");
    p->Add(file + " using 1:" + y + ":" + lo + ":" + hi + " with yerrorbars pt 0" + style + " notitle");
  } else {
    p->Add(file + " using 1:" + lo + ":" + hi + " with filledcurves fs transparent solid 0.15 noborder" + style + " notitle");
    p->Add(file + " using 1:" + y + " with lines dt 2 lw 2" + style + " title '" + PathText(title) + "'");
  }
}

/// The sweep figure of one swept key: four panels against its values, one series per world
/// and mode, each value's trials pooled over the other swept keys.
Figure SweepFigure(const FigureInputs& in, const std::string& pd, const SweepAxis& a) {
  Figure f;
  const ExperimentMeta& m = in.meta;
  const CsvTable& t = in.trials;
  const int cw = t.Col("world"), cs = t.Col("safety"), ca = t.Col(a.name);
  if (ca < 0) return f;
  f.name = "sweep_" + Slug(a.name);
  // The values in increasing order (as given when one is not a number), so lines run left to right.
  std::vector<std::string> values = a.values;
  auto number = [](const std::string& v) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    return end && *end == '\0' && !v.empty() ? x : NAN;
  };
  if (std::all_of(values.begin(), values.end(), [&](const std::string& v) { return std::isfinite(number(v)); }))
    std::stable_sort(values.begin(), values.end(),
                     [&](const std::string& x, const std::string& y) { return number(x) < number(y); });
  std::vector<std::pair<std::string, bool>> files;  // a series' file, whether its mode reads the key
  std::vector<std::string> titles;
  for (const std::string& w : m.world_names)
    for (const std::string& mode : m.modes) {
      const bool reads = ModeReadsAxis(mode, a.name);
      Series d(pd + "/data/" + f.name + "-" + Slug(w) + "-" + mode + ".dat",
               "value n success_pct lo hi collision_pct lo hi speed_mean lo hi stops_mean lo hi (95 % intervals)" +
                   std::string(reads ? "" : "; flown once: the same trials at both ends of the axis"));
      // A mode that does not read the key: its one set of trials, drawn across the values.
      const std::vector<std::string> xs = reads ? values : std::vector<std::string>{values.front(), values.back()};
      for (const std::string& x : xs) {
        std::vector<const std::vector<std::string>*> rows;
        for (const auto& r : t.rows)
          if (r[cw] == w && r[cs] == mode && r[ca] == (reads ? x : "")) rows.push_back(&r);
        if (rows.empty()) continue;
        std::vector<std::string> row = {x};
        for (const std::string& v : SweepStats(t, rows)) row.push_back(v);
        d.Row(row);
      }
      const std::string file = d.Write();
      if (file.empty()) continue;
      files.emplace_back(file, reads);
      titles.push_back(w + "/" + mode + (reads ? "" : " (flown once: does not read " + a.name + ")"));
    }
  if (files.empty()) return f;
  const std::string label = GnuplotText(AxisLabel(a.name)), others = m.sweep.size() > 1 ? " (pooled over the other swept keys)" : "";
  std::ostringstream b;
  b << "set multiplot layout 2,2 title 'Sweep of " << label << others << ": " << GnuplotText(AxisMeaning(a.name))
    << " (95 % intervals)' font ',10'\nset key bottom left font ',8' noenhanced\nset xlabel '" << label << "'\n"
    << "set offsets graph 0.08, graph 0.08, 0, 0\n";  // room for the end points' error bars
  const char* what[4] = {"success (%)", "collisions (% of trials)", "mean speed (m/s)", "stops per trial"};
  for (int q = 0; q < 4; ++q) {
    b << "set ylabel '" << what[q] << "'\n" << (q < 2 ? "set yrange [0:105]\n" : "set yrange [0:*]\n");
    Plot p;
    for (size_t si = 0; si < files.size(); ++si)
      AddSweepSeries(files[si].first, q, static_cast<int>(si) + 1, files[si].second, titles[si], &p);
    b << p.Text();
  }
  b << "unset multiplot\n";
  f.body = b.str();
  f.width = 1100;
  f.height = 760;
  f.caption = "success, collisions, mean speed and stops per trial against " + AxisLabel(a.name) + " (`" + a.name +
              "`), per world and mode" + others + ", each point with its 95 % interval (Wilson for the rates, "
              "Student's t for the means); a mode that does not read the key is flown once and drawn as one dashed "
              "line over its interval";
  return f;
}

std::vector<Figure> SweepFigures(const FigureInputs& in, const std::string& pd) {
  std::vector<Figure> figs;
  for (const SweepAxis& a : in.meta.sweep) {
    Figure f = SweepFigure(in, pd, a);
    if (!f.body.empty()) figs.push_back(f);
  }
  return figs;
}

}  // namespace

std::string StopLetter(size_t i) {
  std::string s(1, static_cast<char>('A' + i % 26));
  if (i >= 26) s += std::to_string(i / 26 + 1);
  return s;
}

void ObstacleOutlines(const World& world, std::string* circles, std::string* boxes) {
  std::ostringstream c, b;
  c << "# x y radius (cylinders and spheres)\n";
  b << "# box outlines, one block per box\n";
  for (const Obstacle& o : world.obstacles) {
    if (o.type != Obstacle::Type::kBox) {
      c << Fixed(o.origin_W.x(), 3) << "," << Fixed(o.origin_W.y(), 3) << "," << Fixed(o.radius, 3) << "\n";
      continue;
    }
    const double cy = std::cos(o.yaw), sy = std::sin(o.yaw);
    const double hx = 0.5 * o.size.x(), hy = 0.5 * o.size.y();
    const double corners[5][2] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}};
    for (const auto& k : corners)
      b << Fixed(o.origin_W.x() + cy * k[0] - sy * k[1], 3) << "," << Fixed(o.origin_W.y() + sy * k[0] + cy * k[1], 3)
        << "\n";
    b << "\n";
  }
  *circles = c.str();
  *boxes = b.str();
}

namespace {

/// The track figure's marks over the tracks: the points the monitor queried, the start, the
/// lettered mode's stops (the C_stop figure carries the same letters) with a line to the
/// point each stopped for, the brake's stops (when not the lettered mode), and the collisions.
void AddMarks(const TrackDrawing& d, const Series& start, const Series& collisions, Plot* plot_) {
  Plot& plot = *plot_;
  const std::string& dd = d.data_prefix;
  if (!d.queried_file.empty() && fs::exists(d.queried_file)) {
    const CsvTable qt = ReadCsv(d.queried_file);
    Series qs(dd + "-queried.dat", "x y: observed points the monitor queried (on; floor left out)");
    const int qx = qt.Col("x"), qy = qt.Col("y");
    if (qx >= 0 && qy >= 0)
      for (const auto& r : qt.rows) qs.Row({r[qx], r[qy]});
    const std::string file = qs.Write();
    if (!file.empty()) plot.Add(file + " using 1:2 with points pt 7 ps 0.25 lc rgb '#ff00aa' title 'queried points (on)'");
  }
  const std::string start_file = start.Write();
  if (!start_file.empty()) plot.Add(start_file + " using 1:2 with points pt 5 ps 1.5 lc rgb '#22aa22' title 'start'");
  const std::string& lm = d.lettered_mode;
  Series stop_pts(dd + "-stops-" + lm + ".dat",
                  lm == "on" ? "x y letter trigger_x trigger_y: the stops of the paper's method"
                             : "x y letter trigger_x trigger_y: the stops under safety " + lm);
  Series brake_pts(dd + "-stops-brake.dat", "x y: the stops of the brake baseline");
  auto stops_of = [&](const std::string& mode) {
    auto it = d.stops.find(mode);
    return it == d.stops.end() ? std::vector<DrawnStop>() : it->second;
  };
  for (const DrawnStop& s : stops_of(lm))
    if (std::isfinite(s.x)) stop_pts.Row({Num(s.x), Num(s.y), Quoted(s.letter), Num(s.tx), Num(s.ty)});
  if (lm != "brake")
    for (const DrawnStop& s : stops_of("brake"))
      if (std::isfinite(s.x)) brake_pts.Row({Num(s.x), Num(s.y)});
  const std::string sp = stop_pts.Write(), bp = brake_pts.Write();
  if (!sp.empty()) {
    plot.Add(sp + " using 1:2:($4-$1):($5-$2) with vectors nohead lw 1 lc rgb '#444444' title 'stop to its trigger point'");
    plot.Add(sp + " using 1:2 with points pt 6 ps 1.6 lw 2 lc rgb 'black' title 'stops (" + lm + ")'");
    plot.Add(sp + " using 1:2:3 with labels offset 1.0,1.0 font ',10' tc rgb 'black' notitle");
  }
  if (!bp.empty()) plot.Add(bp + " using 1:2 with points pt 8 ps 1.3 lw 2 lc rgb '#ee8800' title 'stops (brake)'");
  const std::string cf = collisions.Write();
  if (!cf.empty()) {
    plot.Add(cf + " using 1:2 with points pt 2 ps 3 lw 3 lc rgb '#cc0000' title 'collision'");
    plot.Add(cf + " using 1:2:3 with labels offset 0,-1.4 font ',9' tc rgb '#cc0000' noenhanced notitle");
  }
}

}  // namespace

Figure DrawTrack(const TrackDrawing& d) {
  Figure track;
  track.name = d.name;
  track.width = 1100;
  const std::string& dd = d.data_prefix;
  Plot plot;
  Extent extent;
  // The obstacles' files are comma separated: rewritten with spaces beside the rest.
  const std::string circles = d.circles_file.empty() ? "" : WhitespaceCopy(d.circles_file, dd + "-circles.dat", &extent);
  const std::string boxes = d.boxes_file.empty() ? "" : WhitespaceCopy(d.boxes_file, dd + "-boxes.dat", &extent);
  if (!circles.empty())
    plot.Add(circles + " using 1:2:3 with circles lc rgb '#8b5a2b' fs solid 0.5 noborder title 'obstacles'");
  if (!boxes.empty()) plot.Add(boxes + " using 1:2 with lines lc rgb '#555555' notitle");
  Series collisions(dd + "-collisions.dat", "x y label: collisions");
  Series start(dd + "-start.dat", "x y: the start");
  bool any_track = false;
  for (const auto& [mode, tr] : d.tracks) {
    if (!fs::exists(tr)) continue;
    const CsvTable traj = ReadCsv(tr);
    const int x = traj.Col("x"), y = traj.Col("y");
    if (traj.rows.empty() || x < 0 || y < 0) continue;
    Series xy(dd + "-" + mode + "-xy.dat", "x y: the track under safety " + mode);
    for (const auto& r : traj.rows) {
      xy.Row({r[x], r[y]});
      extent.Add(std::stod(r[x]), std::stod(r[y]));
    }
    plot.Add(xy.Write() + " using 1:2 with lines " + TrackStyle(mode) + " title 'safety " + mode + "'");
    any_track = true;
    if (start.rows() == 0) start.Row({traj.rows.front()[x], traj.rows.front()[y]});
    auto c = d.collided.find(mode);
    if (c != d.collided.end())
      collisions.Row({traj.rows.back()[x], traj.rows.back()[y],
                      Quoted("collision (" + mode + ")" + (c->second.empty() ? "" : ": " + c->second))});
  }
  if (!any_track) return track;
  AddMarks(d, start, collisions, &plot);
  // A frame of the arena's proportions (the plot area is about 950 px wide, the title and
  // the key below take about 230).
  std::string range;
  if (extent.valid()) {
    const double m = 1.0;
    const double dx = extent.x1 - extent.x0 + 2 * m, dy = extent.y1 - extent.y0 + 2 * m;
    track.height = std::clamp(static_cast<int>(230 + 950 * dy / dx), 450, 1400);
    range = "set xrange [" + Num(extent.x0 - m, 2) + ":" + Num(extent.x1 + m, 2) + "]\nset yrange [" +
            Num(extent.y0 - m, 2) + ":" + Num(extent.y1 + m, 2) + "]\n";
  }
  track.body = range + "set size ratio -1\nset title '" + d.title +
               "'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset key below horizontal font ',9'\n" + plot.Text();
  return track;
}

std::string FigureScript(const std::string& pd, const std::vector<Figure>& figs, bool png_only) {
  std::ostringstream gp;
  for (const Figure& f : figs) {
    if (f.body.empty()) continue;
    const std::string out = PathText(pd + "/" + f.name);
    char pdf_size[64];
    std::snprintf(pdf_size, sizeof pdf_size, "%.2fin,%.2fin", f.width / 150.0, f.height / 150.0);
    const std::string terms[3][2] = {
        {"pngcairo size " + std::to_string(f.width) + "," + std::to_string(f.height) + " enhanced font 'DejaVu Sans,11'", ".png"},
        {"svg size " + std::to_string(f.width) + "," + std::to_string(f.height) + " enhanced font 'DejaVu Sans,11' background '#ffffff'", ".svg"},
        {"pdfcairo size " + std::string(pdf_size) + " enhanced font 'DejaVu Sans,8'", ".pdf"}};
    for (const auto& term : terms) {
      if (png_only && term[1] != ".png") continue;
      gp << "reset\nset terminal " << term[0] << "\nset output '" << out << term[1]
         << "'\nset grid\nset datafile separator whitespace\n" << f.body << "unset output\n";
    }
  }
  return gp.str();
}

std::string WriteFigures(const FigureInputs& in, bool* ok) {
  const std::string pd = in.dir + "/plots";
  fs::create_directories(pd + "/data");
  std::vector<Figure> figs = SweepFigures(in, pd);
  figs.push_back(ModesFigure(in, pd));
  figs.push_back(StopCostFigure(in, pd));
  for (const std::string& w : in.meta.world_names) figs.push_back(ScatterFigure(in, pd, w));
  // The drawn trials: the given seeds, or per world the lowest seed with tracks.
  for (const std::string& w : in.meta.world_names) {
    std::vector<long long> seeds;
    if (fs::is_directory(in.dir + "/tracks")) {
      long long lowest = -1;
      for (const auto& e : fs::directory_iterator(in.dir + "/tracks")) {
        std::string tw, mode;
        long long seed;
        if (ParseTrackName(e.path().filename().string(), &tw, &seed, &mode) && tw == w && (lowest < 0 || seed < lowest))
          lowest = seed;
      }
      if (lowest >= 0) seeds.push_back(lowest);
    }
    for (long long seed : in.draw_seeds)
      if (std::find(seeds.begin(), seeds.end(), seed) == seeds.end()) seeds.push_back(seed);
    for (long long seed : seeds) {
      const DrawnTrial d = LoadTrial(in, pd, w, seed);
      figs.push_back(TrackFigure(in, d));
      if (!figs.back().body.empty()) figs.push_back(CStopFigure(in, d));
    }
  }
  *ok = RunGnuplot(pd, FigureScript(pd, figs));
  std::ostringstream md;
  md << "Each figure is in `plots/` as PNG, SVG and PDF (same name); its data in `plots/data/`.";
  if (!in.meta.sweep.empty())
    md << " The stop scatter and the trial figures show the sweep's first grid point only.";
  md << "\n\n";
  for (const Figure& f : figs)
    if (!f.body.empty()) md << "- `plots/" << f.name << ".png`: " << f.caption << ".\n";
  return md.str();
}

}  // namespace skystop::app
