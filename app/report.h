#pragma once
// Experiment outputs (interfaces.md section 5): trials.csv, stops.csv, tracks of the first
// trial of each cell, and the report (report.md + PNG plots drawn with gnuplot) made from
// them. `skystop experiment` writes them; `skystop report` merges shard directories and
// regenerates the report from the merged files alone.

#include "engine/csv.h"
#include "engine/override.h"

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

namespace skystop::app {

// The tables are read and written by the one CSV reader (engine/csv.h).
using skystop::CsvTable;
using skystop::CsvText;
using skystop::ReadCsv;

/// What a column of a table read back must hold.
/// kNumber: a finite number or "nan"; kNonNegative: the same, >= 0; kInteger: 0..2^63-1;
/// kOptionalNumber / kOptionalInteger: the same or empty; kStopKind: escape or fallback.
enum class CsvKind { kText, kNumber, kInteger, kBool, kOutcome, kMode, kNonNegative, kStopKind, kOptionalNumber, kOptionalInteger };
struct CsvColumn {
  const char* name;
  CsvKind kind;
};
/// Checks that every listed column exists and every cell of it holds its kind; throws
/// InputError "PATH:LINE: column 'C': expected ..., got '...'" for the first bad one.
void ValidateCsv(const CsvTable& t, const std::string& path, const std::vector<CsvColumn>& columns);
/// Whether a CSV cell holds a finite number (or "nan", a figure with no value).
bool IsCsvNumber(const std::string& v);
/// The columns `skystop report` reads from trials.csv and stops.csv.
const std::vector<CsvColumn>& TrialCsvColumns();
const std::vector<CsvColumn>& StopCsvColumns();

/// One `--sweep SECTION.KEY=V1,V2,...`: the parameter and its values (canonical text).
struct SweepAxis {
  std::string name;
  std::vector<std::string> values;
};

/// The experiment's description, kept in DIR/experiment.json.
struct ExperimentMeta {
  std::vector<std::string> worlds;   ///< as given (names or files), in order
  std::vector<std::string> world_names;  ///< the worlds' `name` fields, same order
  std::vector<std::string> modes;    ///< safety modes in order
  std::string pilot;
  long long seed = 0;
  int trials = 0;
  std::vector<std::string> shards;   ///< "I/N" of each merged part
  double wall_s = 0;                 ///< summed over parts
  int jobs = 0;
  std::string command;
  std::vector<std::string> overrides;  ///< the `--set` in force, canonical "S.K=V"
  /// The swept parameters: the grid is their cartesian product, every point flying the same
  /// seeds; trials.csv and stops.csv carry one column per axis (named after it).
  std::vector<SweepAxis> sweep;
};

/// Checks one part of an experiment against its experiment.json `m` (its tables validated by
/// ValidateCsv, unread sweep axes collapsed; `dir` names it): each row's world and mode
/// among those the experiment flew, its seed among those the part's shards fly, no trial
/// twice, none missing, every stop of a trial of trials.csv and as many as its stops_issued.
/// InputError "PATH:LINE: column 'C': expected ..., got '...'" for the first problem.
void ValidatePart(const std::string& dir, const ExperimentMeta& m, const CsvTable& trials, const CsvTable& stops);
/// The integer j[key] (a JSON integer, not 1.5 or 1e3) in [lo, hi]; InputError naming the
/// file and field otherwise.
long long JsonInteger(const nlohmann::json& j, const char* key, const std::string& path, long long lo, long long hi);

std::string MetaJson(const ExperimentMeta& m);
ExperimentMeta ReadMeta(const std::string& path);

/// Sorts trial and stop rows into the canonical order (world order, mode order, seed, t).
void SortRows(const ExperimentMeta& m, CsvTable* trials, CsvTable* stops);

/// The per-stop cost columns of stops.csv (optional: older files lack them).
const std::vector<CsvColumn>& StopCostCsvColumns();

/// The 95 % Wilson score interval of a rate, k successes in n trials (NaN, NaN when n = 0).
void Wilson95(int k, int n, double* lo, double* hi);
/// The 95 % interval of the mean of v (Student's t with n - 1 degrees of freedom); NaN, NaN
/// when v holds fewer than two values.
void MeanInterval95(const std::vector<double>& v, double* lo, double* hi);

/// The q-quantile (0..1) of v, linear between order statistics; NaN when v is empty.
double Percentile(std::vector<double> v, double q);

/// Writes plot_dir/plots.gp and runs gnuplot on it (its errors in plot_dir/gnuplot.log).
/// False, with a message on stderr, when gnuplot failed or is missing.
bool RunGnuplot(const std::string& plot_dir, const std::string& script);

/// The --set and --fault of the experiment with, for a sweep, its first grid point's
/// values: what the kept tracks flew.
Overrides FlownOverrides(const ExperimentMeta& m);

/// Writes report.md and plots/ in dir from trials.csv, stops.csv and tracks/ there, with the
/// track and C_stop figures, per world, of the lowest seed that has tracks and of the seeds
/// `draw_seeds` (their tracks must be in tracks/). plots/ is emptied first.
/// Returns false (with a message on stderr) if gnuplot failed; the tables are written anyway.
bool WriteReport(const std::string& dir, const ExperimentMeta& m, const std::vector<long long>& draw_seeds = {});

}  // namespace skystop::app
