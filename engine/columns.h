#pragma once
// The unit and meaning of every column skystop writes in a CSV file (trajectory.csv,
// trials.csv, stops.csv, the tracks, cases.csv, a session's inputs.csv and state.csv), in
// one table. Every output directory's manifest.json lists each CSV's columns with them (the
// CSVs themselves stay plain: a header row, then data), and `skystop params --columns`
// prints the table. A test holds every column written to have an entry.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace skystop {

struct ColumnInfo {
  std::string unit;     ///< SI unit; "1" a count, ratio or score; "" a text label or a flag
  std::string meaning;  ///< one line
};

/// The column's unit and meaning; a swept parameter's column ("safety.beta", "fault.wind.speed")
/// takes its parameter's. False when `name` is not a column skystop writes.
bool DescribeColumn(const std::string& name, ColumnInfo* info);

/// A CSV header row ("t,x,y") described: [{"name": "t", "unit": "s", "meaning": ...}, ...];
/// an undeclared column gets "unit": null (a test holds there is none).
nlohmann::ordered_json ColumnsJson(const std::string& header_row);

/// Every declared column's name, in the table's order (parameters not included).
std::vector<std::string> ColumnNames();

}  // namespace skystop
