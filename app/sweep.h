#pragma once
// A sweep's grid as each safety mode sees it. A mode is flown at every value of the swept
// keys it reads; a key it cannot read makes no new trial. `off` reads no safety.* key, so
// `--sweep safety.beta=0.2,0.4 --safety off,on` flies each `off` seed once. In trials.csv and
// stops.csv such a trial's cell of a key it does not read is empty: the one trial stands for
// every value of that key (it was flown with the key's first value, as the kept tracks are).

#include "app/report.h"

#include <string>
#include <vector>

namespace skystop::app {

/// Whether the trials of safety mode `mode` can depend on the swept key `axis`
/// ("safety.beta", "fault.wind.speed", "vehicle.mass"). `off` passes the pilot's command
/// through unchanged; its monitor runs only for the logged C_stop columns of the track
/// (not trials.csv), so no safety.* key changes its trial. Every other mode reads every key.
bool ModeReadsAxis(const std::string& mode, const std::string& axis);

/// Every point of the grid of `axes`, one value per axis (the first axis slowest, the last
/// fastest: the order the experiment flies and the report lists them).
std::vector<std::vector<std::string>> GridPoints(const std::vector<SweepAxis>& axes);

/// The axis cells a trial of `mode` writes at the grid point `values` (one per axis, in the
/// axes' order): the value where the mode reads the axis, "" where it does not.
std::vector<std::string> PointCells(const std::string& mode, const std::vector<SweepAxis>& axes,
                                    const std::vector<std::string>& values);

/// For each point of `points` (GridPoints order), whether `mode` flies there: at the first
/// point of each combination of values of the keys it reads (so the keys it does not read
/// take their first values), and at no other.
std::vector<bool> FlownPoints(const std::string& mode, const std::vector<SweepAxis>& axes,
                              const std::vector<std::vector<std::string>>& points);

/// Checks the axis columns of trials.csv or stops.csv (`path` names the file): a finite
/// number where the row's mode reads the axis, a number or "" where it does not. InputError
/// "PATH:LINE: column 'C': expected ..., got '...'" for the first bad cell.
void ValidateSweepCells(const CsvTable& t, const std::string& path, const ExperimentMeta& m);

/// A table of a directory written before a mode was flown once per value of the keys it reads
/// (it then held one copy of such a trial at every grid point, every cell filled): keeps the
/// copy at the first value of each key the mode does not read and empties those cells. Rows
/// already in the new form are unchanged, so it may be applied to any table.
void CollapseUnreadAxes(const ExperimentMeta& m, CsvTable* table);

/// The axis cells of trials.csv/stops.csv rows, in the axes' order (columns missing: "").
std::vector<std::string> AxisCells(const CsvTable& t, const std::vector<SweepAxis>& axes,
                                   const std::vector<std::string>& row);

/// A swept key named for a reader, from the parameter table: its name and unit
/// ("beta (dimensionless)", "always stop distance (m)", "wind speed fault (m/s)").
std::string AxisLabel(const std::string& axis);
/// The key's one-line meaning from the parameter table ("" when it has none).
std::string AxisMeaning(const std::string& axis);

}  // namespace skystop::app
