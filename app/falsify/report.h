#pragma once
// `skystop falsify`'s outputs: cases.csv (one row per case and mode), falsify.json (what was
// asked for, which shards, the wall time), report.md and plots/ made from those two alone,
// so that `skystop falsify --merge` can rebuild them from shard directories.

#include "app/falsify/search.h"
#include "app/report.h"

#include <map>
#include <string>
#include <vector>

namespace skystop::app::falsify {

/// The campaign's description, kept in DIR/falsify.json.
struct FalsifyMeta {
  std::vector<std::string> families;  ///< canonical order
  std::vector<std::string> modes;     ///< as given
  int trials = 0;
  long long seed = 0;
  std::vector<std::string> shards;    ///< "I/N" of each part
  double wall_s = 0;                  ///< summed over parts
  int jobs = 0;
  std::string command;
  double hull_radius = 0;               ///< m, the vehicle's
  double required_start_clearance = 0;  ///< m, hull clearance a case must start with
  std::vector<std::string> overrides;   ///< the `--set` in force, canonical "S.K=V"
  int branches = 0;                     ///< --branches (0: none)
};

std::string FalsifyMetaJson(const FalsifyMeta& m);
/// Throws InputError naming the file.
FalsifyMeta ReadFalsifyMeta(const std::string& path);

/// Checks a part's cases.csv (read back: `path` names it) against its falsify.json `m`:
/// every column the report reads present, each cell of its kind, no column twice, each
/// row's family and mode among those the campaign flew. InputError naming file, line, column.
void ValidateCases(const CsvTable& t, const std::string& path, const FalsifyMeta& m);

/// The columns of cases.csv.
const std::vector<std::string>& CaseColumns();
/// One row of cases.csv.
std::vector<std::string> CaseRow(const Case& c, const Run& r);
/// Sorts rows by case id, then by the mode order.
void SortCaseRows(const std::vector<std::string>& modes, CsvTable* t);

/// The failure directory's name and its replay command (run from inside that directory).
std::string FailureDirName(const std::string& case_id, const std::string& mode);
std::string ReplayCommand(const std::string& mode, const std::string& seed, const std::string& max_time,
                          const std::vector<std::string>& overrides = {});

/// The figures of the last line.
struct Totals {
  int cases = 0;         ///< distinct cases (branches not counted)
  int branches = 0;      ///< branch rows (search.h: BranchRun)
  int branch_collisions = 0;  ///< observable collisions among them (also in safety_collisions)
  int off_collides = 0;  ///< cases whose off run collided
  int safety_collisions = 0;  ///< observable collisions under modes other than off
  bool has_off = false;
  std::map<std::string, int> per_mode;  ///< the same, per mode
};
Totals CountTotals(const CsvTable& t);
/// "falsify: N cases, M where off collides, K collisions with safety on (observable)".
std::string LastLine(const Totals& t);

/// Writes report.md and plots/ in dir from the cases table. False if gnuplot failed or is
/// missing (the report is written anyway, without the plot).
bool WriteFalsifyReport(const std::string& dir, const FalsifyMeta& m, const CsvTable& cases);

}  // namespace skystop::app::falsify
