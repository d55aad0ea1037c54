#pragma once
// The experiment report's figures (report.h has the tables). Each figure is one gnuplot
// body, drawn three times: PNG for report.md, SVG and PDF for a paper. The data each figure
// plots is selected here, in C++, by column name, and written to plots/data/ as small
// whitespace-separated files (one per series), so the gnuplot script holds no column
// numbers and no filtering.

#include "app/report.h"
#include "safety/params.h"

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace skystop {
struct World;
}

namespace skystop::app {

/// One figure: a gnuplot body (everything after the terminal and output: a plot, or a
/// multiplot) and its size in PNG pixels; `caption` is report.md's line for it. An empty
/// body draws nothing.
struct Figure {
  std::string name, body, caption;
  int width = 900, height = 560;
};

/// The gnuplot script drawing every figure as plot_dir/NAME.png, .svg and .pdf (only the PNG
/// with png_only), each from a reset state (so no figure's settings leak into the next).
std::string FigureScript(const std::string& plot_dir, const std::vector<Figure>& figs, bool png_only = false);

/// What the figures are drawn from.
struct FigureInputs {
  std::string dir;  ///< the experiment directory (trials.csv, stops.csv, tracks/ there)
  ExperimentMeta meta;
  CsvTable trials, stops;
  /// The safety parameters the drawn trials flew (the shipped ones with the experiment's
  /// --set and, with a sweep, its first grid point): beta and w1..w3 draw the boundaries.
  safety::SafetyParams params;
  /// Seeds of the trials to draw (track and C_stop figures) besides, per world, the lowest
  /// seed that has tracks.
  /// The figures call a seed's trial number seed - meta.seed + 1 (interfaces.md section 5).
  std::vector<long long> draw_seeds;
};

/// A trial's track files in tracks/: "<world>-<seed>-<mode>-traj.csv". False when `name`
/// is not one.
bool ParseTrackName(const std::string& name, std::string* world, long long* seed, std::string* mode);

/// Text for a single-quoted gnuplot string in enhanced mode: the enhanced-text specials
/// (_ ^ @ & ~ { } \) of user text (world names, parameter names) print as themselves.
std::string GnuplotText(const std::string& s);

/// A stop's letter in its trial, in time order: A..Z, then A2..Z2, ...
std::string StopLetter(size_t i);

/// A stop as a figure marks it: its letter, the rule that fired, when, where, its C_stop and
/// the point it stopped for (x, y in m; NaN where unknown).
struct DrawnStop {
  std::string letter, trigger;
  double t, x, y, c_stop, tx, ty;
};

/// What a top-down track figure draws: an experiment trial's figure (every mode's track) and
/// a play session's debrief.png (its one flight) both go through DrawTrack.
struct TrackDrawing {
  std::string name;         ///< the figure's name (NAME.png)
  std::string data_prefix;  ///< its data files are PREFIX-*.dat
  std::string title;        ///< gnuplot text (GnuplotText applied to user text)
  /// The obstacles (ObstacleOutlines' formats) and the points the monitor queried (CSV x,y,z);
  /// "" or an absent file: not drawn.
  std::string circles_file, boxes_file, queried_file;
  /// (safety mode, trajectory CSV as WriteTrajectoryCsv writes it), in drawing order.
  std::vector<std::pair<std::string, std::string>> tracks;
  std::map<std::string, std::vector<DrawnStop>> stops;  ///< per mode, in time order, lettered
  std::string lettered_mode = "on";  ///< the mode whose stops are lettered (brake's drawn plain otherwise)
  std::map<std::string, std::string> collided;  ///< mode -> the object its flight hit
};

/// The top-down track figure: obstacles, tracks, the start, the lettered stops with a line to
/// each one's trigger point, collisions. Its caption is the caller's; empty body when no track
/// has rows.
Figure DrawTrack(const TrackDrawing& d);

/// A world's obstacles as the track figure reads them: circles "x,y,radius" (cylinders and
/// spheres) and box outlines "x,y" (one blank-line separated block per box).
void ObstacleOutlines(const World& world, std::string* circles, std::string* boxes);

/// Writes plots/data/, plots/plots.gp and every figure as PNG, SVG and PDF under
/// dir/plots; returns report.md's list of figures (markdown). `ok` is false when gnuplot
/// failed (a message is on stderr; the list is still returned).
std::string WriteFigures(const FigureInputs& in, bool* ok);

}  // namespace skystop::app
