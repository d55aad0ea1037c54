#pragma once
// The one CSV reader and writer: RFC 4180 (fields with commas, quotes or line breaks are
// quoted, "" inside quotes is a quote), UTF-8 text, one header row, every row as wide as
// the header, blank lines skipped. The experiment and falsify tables, their reports and the
// sessions' inputs.csv are read through it.

#include <string>
#include <vector>

namespace skystop {

/// A CSV's cells as text, keyed by the header.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  ///< the file line each row starts on (read tables; may be empty)
  int Col(const std::string& name) const;  ///< -1 when absent
  /// "PATH:LINE" of row r (the row's number after the header when lines are unknown).
  std::string Where(const std::string& path, size_t r) const;
};

/// Reads a CSV file; throws InputError naming the file and line.
CsvTable ReadCsv(const std::string& path);
/// The same from text (`path` names it in messages).
CsvTable ParseCsv(const std::string& text, const std::string& path);
/// Writes the table as RFC 4180 CSV, quoting only the fields that need it.
std::string CsvText(const CsvTable& t);

}  // namespace skystop
