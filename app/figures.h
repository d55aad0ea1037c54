#pragma once
// The experiment report's figures (report.h has the tables). Each figure is one gnuplot
// body, drawn three times: PNG for report.md, SVG and PDF for a paper. The data each figure
// plots is selected here, in C++, by column name, and written to plots/data/ as small
// whitespace-separated files (one per series), so the gnuplot script holds no column
// numbers and no filtering.

#include "app/report.h"
#include "safety/params.h"

#include <string>
#include <vector>

namespace skystop::app {

/// One figure: a gnuplot body (everything after the terminal and output: a plot, or a
/// multiplot) and its size in PNG pixels; `caption` is report.md's line for it. An empty
/// body draws nothing.
struct Figure {
  std::string name, body, caption;
  int width = 900, height = 560;
};

/// The gnuplot script drawing every figure as plot_dir/NAME.png, .svg and .pdf, each from a
/// reset state (so no figure's settings leak into the next).
std::string FigureScript(const std::string& plot_dir, const std::vector<Figure>& figs);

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

/// Writes plots/data/, plots/plots.gp and every figure as PNG, SVG and PDF under
/// dir/plots; returns report.md's list of figures (markdown). `ok` is false when gnuplot
/// failed (a message is on stderr; the list is still returned).
std::string WriteFigures(const FigureInputs& in, bool* ok);

}  // namespace skystop::app
