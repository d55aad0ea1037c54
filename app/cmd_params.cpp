// `skystop params`: the parameter reference (interfaces.md section 6), from the one table
// (engine/param_table.h); `--write DIR` writes the commented parameter files.
#include "app/commands.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/columns.h"
#include "engine/param_table.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

namespace skystop::app {
namespace {

struct ParamsOptions {
  std::string write, section;
  bool markdown = false, columns = false;
};

int Params(const ParamsOptions& o) {
  try {
    const auto& sections = ParamSections();
    if (!o.section.empty() && o.section != "fault" &&
        std::find(sections.begin(), sections.end(), o.section) == sections.end())
      throw InputError("--section: expected vehicle, sensor, safety, operator or fault, got '" + o.section + "'");
    if (!o.write.empty() && o.section == "fault")
      throw InputError("--section fault --write: faults have no file; they are given with --fault NAME=VALUE");
    if (!o.write.empty()) {
      const OutputLock lock = PrepareOutputDir(o.write, "--write");
      std::vector<std::string> names;
      for (const std::string& s : sections)
        if (o.section.empty() || s == o.section) names.push_back(s);
      auto file = [&](const std::string& s) { return o.write + "/" + (s == "operator" ? "operator.yaml" : s + ".yaml"); };
      for (const std::string& s : names)  // every target checked before the first is written
        if (const std::string bad = OutputTargetProblem(file(s)); !bad.empty()) throw InputError(file(s) + ": " + bad);
      for (const std::string& s : names) {
        WriteFileAtomic(file(s), SectionYaml(s));
        std::printf("wrote %s\n", file(s).c_str());
      }
      return 0;
    }
    if (o.columns) {  // the CSV columns' units (every output manifest lists them per file)
      std::printf("%-26s %-6s %s\n", "column", "unit", "meaning");
      for (const std::string& n : ColumnNames()) {
        ColumnInfo c;
        DescribeColumn(n, &c);
        std::printf("%-26s %-6s %s\n", n.c_str(), c.unit.empty() ? "-" : c.unit.c_str(), c.meaning.c_str());
      }
      return 0;
    }
    if (o.markdown) {
      std::printf("%s", ParamReferenceMarkdown().c_str());
      return 0;
    }
    std::printf("%-40s %-8s %-22s %-18s %s\n", "parameter", "unit", "default", "range", "meaning");
    for (const ParamDecl& d : ParamTable()) {
      if (!o.section.empty() && d.section != o.section) continue;
      std::string range = d.type == ParamType::kBool       ? "true|false"
                          : d.type == ParamType::kUnsigned ? ">= 0"
                                                           : d.Expected();
      if (d.type != ParamType::kBool && d.type != ParamType::kUnsigned) {
        const size_t a = range.find_first_of("[("), b = range.find(']');
        range = range.substr(a, b - a + 1);
      }
      std::string meaning = d.meaning;
      if (!d.derived.empty()) meaning += " [derived: " + d.derived + "]";
      std::printf("%-40s %-8s %-22s %-18s %s\n", d.Name().c_str(), d.unit.c_str(),
                  ParamDefaultText(d).c_str(), range.c_str(), meaning.c_str());
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop params: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterParams(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<ParamsOptions>();
  CLI::App* sub = root.add_subcommand(
      "params", "List every parameter (name, unit, default, range, meaning), or write the files");
  sub->add_option("--write", o->write, "write the commented parameter files (vehicle, sensor, safety, operator) into DIR");
  sub->add_option("--section", o->section, "only this section: vehicle | sensor | safety | operator | fault");
  sub->add_flag("--markdown", o->markdown, "print the reference as a Markdown table");
  sub->add_flag("--columns", o->columns, "list every CSV column skystop writes, with its unit and meaning");
  sub->footer("Example: skystop params --section safety\n"
              "         skystop params --write my-assets && SKYSTOP_ASSETS=... (copy assets/, edit)\n"
              "Override any of them for one command: --set safety.beta=0.25");
  commands->push_back({sub, [o] { return Params(*o); }});
}

}  // namespace skystop::app
