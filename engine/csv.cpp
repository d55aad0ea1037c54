#include "engine/csv.h"

#include "engine/errors.h"

#include <algorithm>
#include <sstream>

namespace skystop {


std::string CsvTable::Where(const std::string& path, size_t r) const {
  return path + ":" + std::to_string(r < lines.size() ? lines[r] : static_cast<int>(r) + 2);
}

int CsvTable::Col(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable ReadCsv(const std::string& path) { return ParseCsv(ReadInputFile(path), path); }

CsvTable ParseCsv(const std::string& text, const std::string& path) {
  // Names and labels reach manifest.json and the figures: text, in UTF-8.
  const size_t bad = FirstInvalidUtf8(text);
  if (bad != std::string::npos) {
    // Name the column by counting the commas before the byte (the message's only use).
    const size_t start = text.rfind('\n', bad) == std::string::npos ? 0 : text.rfind('\n', bad) + 1;
    const long col = std::count(text.begin() + start, text.begin() + bad, ',');
    std::string name;
    const std::string first = text.substr(0, text.find('\n'));
    std::stringstream header(first);
    for (long i = 0; std::getline(header, name, ',') && i < col; ++i) {}
    const int line = LineOf(text, bad);
    throw InputError(path + ":" + std::to_string(line) + ": " +
                     (line > 1 && FirstInvalidUtf8(first) == std::string::npos ? "column '" + name + "': " : "") +
                     "expected UTF-8 text");
  }
  CsvTable t;
  std::vector<std::string> row;
  std::string cur;
  bool quoted = false, field_started = false;
  int line = 1, row_line = 1;
  auto end_row = [&](bool last) {
    if (last && row.empty() && cur.empty() && !field_started) return;  // trailing newline
    row.push_back(cur);
    cur.clear();
    field_started = false;
    if (row.size() == 1 && row[0].empty()) {  // a blank line
      row.clear();
      return;
    }
    if (t.header.empty()) {
      t.header = row;
    } else if (row.size() != t.header.size()) {
      throw InputError(path + ":" + std::to_string(row_line) + ": expected " +
                       std::to_string(t.header.size()) + " fields, got " + std::to_string(row.size()));
    } else {
      t.rows.push_back(row);
      t.lines.push_back(row_line);
    }
    row.clear();
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        cur += c;
      }
    } else if (c == '"' && cur.empty() && !field_started) {
      quoted = field_started = true;
    } else if (c == ',') {
      row.push_back(cur);
      cur.clear();
      field_started = false;
    } else if (c == '\n') {
      end_row(false);
      row_line = ++line;
    } else if (c != '\r') {
      cur += c;
      field_started = true;
    }
  }
  if (quoted) throw InputError(path + ":" + std::to_string(row_line) + ": a quoted field is not closed");
  end_row(true);
  if (t.header.empty()) throw InputError(path + ":1: expected a header row");
  return t;
}

std::string CsvText(const CsvTable& t) {
  std::string s;
  auto field = [&](const std::string& f) {
    if (f.find_first_of(",\"\r\n") == std::string::npos) {
      s += f;
      return;
    }
    s += '"';
    for (char c : f) s += c == '"' ? std::string("\"\"") : std::string(1, c);
    s += '"';
  };
  auto line = [&](const std::vector<std::string>& r) {
    for (size_t i = 0; i < r.size(); ++i) {
      if (i) s += ",";
      field(r[i]);
    }
    s += "\n";
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  return s;
}

}  // namespace skystop
