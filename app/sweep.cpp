#include "app/sweep.h"

#include "engine/errors.h"
#include "engine/param_table.h"

#include <set>

namespace skystop::app {

namespace {

/// The section of a swept key ("safety" of "safety.beta", "fault" of "fault.wind.speed").
std::string SectionOf(const std::string& axis) { return axis.substr(0, axis.find('.')); }

const ParamDecl* DeclOf(const std::string& axis) {
  const size_t dot = axis.find('.');
  if (dot == std::string::npos) return nullptr;
  return FindParam(axis.substr(0, dot), axis.substr(dot + 1));
}

}  // namespace

bool ModeReadsAxis(const std::string& mode, const std::string& axis) {
  return !(mode == "off" && SectionOf(axis) == "safety");
}

std::vector<std::vector<std::string>> GridPoints(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::string>> points(1);
  for (const SweepAxis& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points)
      for (const std::string& v : a.values) {
        next.push_back(p);
        next.back().push_back(v);
      }
    points = std::move(next);
  }
  return points;
}

std::vector<std::string> PointCells(const std::string& mode, const std::vector<SweepAxis>& axes,
                                    const std::vector<std::string>& values) {
  SKYSTOP_CHECK(values.size() == axes.size());
  std::vector<std::string> cells;
  for (size_t i = 0; i < axes.size(); ++i) cells.push_back(ModeReadsAxis(mode, axes[i].name) ? values[i] : "");
  return cells;
}

std::vector<bool> FlownPoints(const std::string& mode, const std::vector<SweepAxis>& axes,
                              const std::vector<std::vector<std::string>>& points) {
  std::set<std::vector<std::string>> seen;
  std::vector<bool> flown;
  for (const auto& p : points) flown.push_back(seen.insert(PointCells(mode, axes, p)).second);
  return flown;
}

void ValidateSweepCells(const CsvTable& t, const std::string& path, const ExperimentMeta& m) {
  const int cs = t.Col("safety");
  for (const SweepAxis& a : m.sweep) {
    const int c = t.Col(a.name);
    if (c < 0) throw InputError(path + ":1: column '" + a.name + "': missing from the header (a swept key)");
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string& v = t.rows[r][c];
      const bool reads = cs < 0 || ModeReadsAxis(t.rows[r][cs], a.name);
      if (v.empty() ? !reads : IsCsvNumber(v)) continue;
      throw InputError(path + ":" + std::to_string(r + 2) + ": column '" + a.name + "': expected " +
                       (reads ? "a finite number" : "a finite number or empty (the mode does not read it)") +
                       ", got '" + v + "'");
    }
  }
}

std::vector<std::string> AxisCells(const CsvTable& t, const std::vector<SweepAxis>& axes,
                                   const std::vector<std::string>& row) {
  std::vector<std::string> cells;
  for (const SweepAxis& a : axes) {
    const int c = t.Col(a.name);
    cells.push_back(c < 0 ? "" : row[c]);
  }
  return cells;
}

void CollapseUnreadAxes(const ExperimentMeta& m, CsvTable* table) {
  const int cs = table->Col("safety");
  if (cs < 0 || m.sweep.empty()) return;
  std::vector<std::vector<std::string>> kept;
  for (std::vector<std::string>& r : table->rows) {
    bool keep = true;
    for (const SweepAxis& a : m.sweep) {
      const int c = table->Col(a.name);
      if (c < 0 || ModeReadsAxis(r[cs], a.name) || r[c].empty()) continue;
      keep = keep && r[c] == a.values.front();  // the copy flown at the first value stays
      r[c].clear();
    }
    if (keep) kept.push_back(std::move(r));
  }
  table->rows = std::move(kept);
}

std::string AxisLabel(const std::string& axis) {
  const ParamDecl* d = DeclOf(axis);
  if (!d) return axis;
  std::string name = d->key;
  for (char& ch : name)
    if (ch == '_' || ch == '.') ch = ' ';
  if (d->section == "fault") name += " fault";
  return name + " (" + (d->unit.empty() ? "dimensionless" : d->unit) + ")";
}

std::string AxisMeaning(const std::string& axis) {
  const ParamDecl* d = DeclOf(axis);
  return d ? d->meaning : "";
}

}  // namespace skystop::app
