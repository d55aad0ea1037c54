#include "app/falsify/report.h"

#include "app/figures.h"

#include "app/campaign.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/number.h"
#include "engine/text.h"
#include "engine/param_table.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace skystop::app::falsify {
namespace fs = std::filesystem;

std::string FalsifyMetaJson(const FalsifyMeta& m) {
  nlohmann::ordered_json j;
  j["kind"] = "falsify";
  j["families"] = m.families;
  j["modes"] = m.modes;
  j["trials"] = m.trials;
  j["seed"] = m.seed;
  j["shards"] = m.shards;
  j["wall_s"] = std::round(m.wall_s * 100) / 100;
  j["jobs"] = m.jobs;
  j["command"] = m.command;
  j["hull_radius_m"] = m.hull_radius;
  j["required_start_clearance_m"] = m.required_start_clearance;
  j["overrides"] = m.overrides;
  j["branches"] = m.branches;
  return j.dump(2) + "\n";
}

namespace {

std::string JoinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + EscapeForTerminal(x);
  return s;
}

// The families and modes of a campaign: known, each once.
void CheckMetaLists(const FalsifyMeta& m, const std::string& path) {
  const std::vector<std::string>& known = FamilyNames();
  auto once = [&](const std::vector<std::string>& v, const char* field, const std::vector<std::string>& allowed) {
    if (v.empty()) throw InputError(path + ": field '" + field + "': expected a list, got an empty one");
    for (size_t i = 0; i < v.size(); ++i) {
      if (std::find(allowed.begin(), allowed.end(), v[i]) == allowed.end())
        throw InputError(path + ": field '" + field + "': expected one of " + JoinNames(allowed) + ", got '" +
                         EscapeForTerminal(v[i]) + "'");
      if (std::find(v.begin(), v.begin() + static_cast<long>(i), v[i]) != v.begin() + static_cast<long>(i))
        throw InputError(path + ": field '" + field + "': expected each once, got '" + EscapeForTerminal(v[i]) + "' twice");
    }
  };
  once(m.families, "families", known);
  once(m.modes, "modes", {"off", "on", "brake", "limiter"});
}

}  // namespace

void ValidateCases(const CsvTable& t, const std::string& path, const FalsifyMeta& m) {
  ValidateCsv(t, path,
              {{"case", CsvKind::kText}, {"family", CsvKind::kText}, {"seed", CsvKind::kInteger},
               {"mode", CsvKind::kMode}, {"outcome", CsvKind::kOutcome}, {"collided", CsvKind::kBool},
               {"min_clearance_m", CsvKind::kNumber}, {"observable", CsvKind::kBool},
               {"excluded_reason", CsvKind::kText}, {"parent", CsvKind::kText}, {"round", CsvKind::kText},
               {"start_clearance_m", CsvKind::kNumber}, {"score", CsvKind::kNumber},
               {"stops_issued", CsvKind::kInteger}, {"time_s", CsvKind::kNonNegative},
               {"max_time_s", CsvKind::kNonNegative}, {"collision_object", CsvKind::kText},
               {"collision_t", CsvKind::kOptionalNumber}, {"contact_speed_mps", CsvKind::kOptionalNumber},
               {"seen_cells", CsvKind::kOptionalInteger}, {"failure_mode", CsvKind::kText},
               {"params", CsvKind::kText}});
  const int cc = t.Col("case"), cf = t.Col("family"), cm = t.Col("mode"), cx = t.Col("excluded_reason"),
            cr = t.Col("round"), cs = t.Col("stops_issued"), cmt = t.Col("max_time_s");
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    auto bad = [&](int col, const std::string& expected) {
      throw InputError(t.Where(path, r) + ": column '" + t.header[static_cast<size_t>(col)] + "': expected " + expected +
                       ", got '" + EscapeForTerminal(row[static_cast<size_t>(col)]) + "'");
    };
    if (const std::string why = NameProblem(row[cc]); !why.empty() || row[cc].find('/') != std::string::npos)
      bad(cc, "a case name (no '/', " + (why.empty() ? std::string("no control character") : why) + ")");
    if (std::find(m.families.begin(), m.families.end(), row[cf]) == m.families.end())
      bad(cf, "a family the campaign flew (" + JoinNames(m.families) + ")");
    if (std::find(m.modes.begin(), m.modes.end(), row[cm]) == m.modes.end())
      bad(cm, "a mode the campaign flew (" + JoinNames(m.modes) + ")");
    const std::string& x = row[cx];
    if (!x.empty() && x != "start_too_close" && x != "unseen_at_contact")
      bad(cx, "nothing, start_too_close or unseen_at_contact");
    long long round = 0;
    const std::string& rd = row[cr];
    if (rd != "random" && !(rd.rfind("search-", 0) == 0 && ParseInt64(rd.substr(7), &round, 1, 1000000)))
      bad(cr, "random or search-N");
    long long stops = 0;
    if (!ParseInt64(row[cs], &stops, 0, 1000000000)) bad(cs, "an integer in [0, 10^9]");
    double max_time = 0;
    if (!ParseDecimal(row[cmt], &max_time) || max_time > 1e6) bad(cmt, "seconds in [0, 10^6]");
  }
}

FalsifyMeta ReadFalsifyMeta(const std::string& path) {
  const std::string text = ReadFileOr(path, "is this a falsify directory?");
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.value("kind", "") != "falsify") throw std::runtime_error("field 'kind': expected \"falsify\"");
    FalsifyMeta m;
    m.families = j.at("families").get<std::vector<std::string>>();
    m.modes = j.at("modes").get<std::vector<std::string>>();
    m.trials = static_cast<int>(JsonInteger(j, "trials", path, 1, 1000000));
    m.seed = JsonInteger(j, "seed", path, 0, 9223372036854775807ll);
    m.shards = j.at("shards").get<std::vector<std::string>>();
    m.wall_s = j.at("wall_s").get<double>();
    m.jobs = j.contains("jobs") ? static_cast<int>(JsonInteger(j, "jobs", path, 0, 100000)) : 0;
    m.command = j.value("command", "");
    m.hull_radius = j.at("hull_radius_m").get<double>();
    m.required_start_clearance = j.at("required_start_clearance_m").get<double>();
    m.overrides = j.value("overrides", std::vector<std::string>{});
    m.branches = j.contains("branches") ? static_cast<int>(JsonInteger(j, "branches", path, 0, 1000000)) : 0;
    CheckMetaLists(m, path);
    for (const auto& [field, v] : {std::pair<const char*, double>{"wall_s", m.wall_s}, {"hull_radius_m", m.hull_radius},
                                   {"required_start_clearance_m", m.required_start_clearance}})
      if (!std::isfinite(v) || v < 0)
        throw InputError(path + ": field '" + field + "': expected a finite number >= 0");
    return m;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": not a valid falsify.json (" + std::string(e.what()) + ")");
  }
}

const std::vector<std::string>& CaseColumns() {
  static const std::vector<std::string> kColumns = {
      "case", "family", "seed", "mode", "outcome", "collided", "min_clearance_m", "observable",
      "excluded_reason", "parent", "round", "start_clearance_m", "min_ground_clearance_m", "score",
      "stops_issued", "time_s", "max_time_s", "max_speed_mps", "collision_object", "collision_t",
      "contact_speed_mps", "seen_cells", "failure_mode", "params", "branch"};
  return kColumns;
}

std::vector<std::string> CaseRow(const Case& c, const Run& r) {
  const TrialSummary& s = r.summary;
  std::string excluded;
  if (c.start_too_close) excluded = "start_too_close";
  else if (s.collided && !r.seen_at_contact) excluded = "unseen_at_contact";
  return {c.id, c.spec.family, std::to_string(c.spec.seed), MethodName(r.mode), s.outcome, s.collided ? "true" : "false",
          Fixed(r.min_clearance), Observable(c, r) ? "true" : "false", excluded, c.parent,
          c.round < 0 ? "random" : "search-" + std::to_string(c.round + 1), Fixed(c.start_clearance),
          Fixed(r.min_ground_clearance), Fixed(r.Score()), std::to_string(s.stops.size()), Fixed(s.time_s, 3),
          Fixed(c.spec.max_time, 1), Fixed(s.max_speed_mps, 3), s.collided ? s.collision.object : "",
          s.collided ? Fixed(s.collision.t, 3) : "", s.collided ? Fixed(r.contact_speed, 3) : "",
          s.collided ? std::to_string(r.seen_cells) : "", s.failure_mode, c.spec.params, c.branch};
}

void SortCaseRows(const std::vector<std::string>& modes, CsvTable* t) {
  const int cc = t->Col("case"), cm = t->Col("mode");
  auto rank = [&](const std::string& m) { return std::find(modes.begin(), modes.end(), m) - modes.begin(); };
  std::stable_sort(t->rows.begin(), t->rows.end(), [&](const auto& a, const auto& b) {
    return a[cc] != b[cc] ? a[cc] < b[cc] : rank(a[cm]) < rank(b[cm]);
  });
}

std::string FailureDirName(const std::string& case_id, const std::string& mode) { return case_id + "-" + mode; }

std::string ReplayCommand(const std::string& mode, const std::string& seed, const std::string& max_time,
                          const std::vector<std::string>& overrides) {
  return "skystop run --world world.yaml --pilot pilot.yaml --safety " + mode + " --seed " + seed +
         " --max-time " + max_time + SetArgs(overrides) + " --json";
}

Totals CountTotals(const CsvTable& t) {
  Totals out;
  const int cc = t.Col("case"), cm = t.Col("mode"), ck = t.Col("collided"), co = t.Col("observable");
  const int cb = t.Col("branch");  // absent in campaigns from before branches
  std::set<std::string> cases;
  for (const auto& r : t.rows) {
    const bool collided = r[ck] == "true";
    if (cb >= 0 && !r[cb].empty()) {
      ++out.branches;
      const bool hit = collided && r[co] == "true";
      out.branch_collisions += hit;
      out.safety_collisions += hit;
      out.per_mode[r[cm]] += hit;
      continue;
    }
    cases.insert(r[cc]);
    if (r[cm] == "off") {
      out.has_off = true;
      out.off_collides += collided;
    } else {
      out.per_mode[r[cm]] += 0;
      if (collided && r[co] == "true") {
        ++out.safety_collisions;
        ++out.per_mode[r[cm]];
      }
    }
  }
  out.cases = static_cast<int>(cases.size());
  return out;
}

std::string LastLine(const Totals& t) {
  return "falsify: " + std::to_string(t.cases) + " cases, " + std::to_string(t.off_collides) +
         " where off collides, " + std::to_string(t.safety_collisions) + " collisions with safety on (observable)";
}

namespace {

bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string Pct(int k, size_t n) {
  if (n == 0) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.0f %%", 100.0 * k / n);
  return b;
}

}  // namespace

namespace {

/// The columns the report reads, found once; branch rows told apart (absent column: none).
struct Cols {
  explicit Cols(const CsvTable& t)
      : cc(t.Col("case")), cf(t.Col("family")), cm(t.Col("mode")), cout_(t.Col("outcome")),
        ck(t.Col("collided")), cl(t.Col("min_clearance_m")), cob(t.Col("observable")),
        cx(t.Col("excluded_reason")), cr(t.Col("round")), cs(t.Col("stops_issued")), cseed(t.Col("seed")),
        cmt(t.Col("max_time_s")), cobj(t.Col("collision_object")), ct(t.Col("collision_t")),
        cv(t.Col("contact_speed_mps")), cfm(t.Col("failure_mode")), cpar(t.Col("params")),
        csc(t.Col("score")), cst(t.Col("start_clearance_m")), cseen(t.Col("seen_cells")), cb(t.Col("branch")),
        cpa(t.Col("parent")) {}
  bool Branch(const std::vector<std::string>& r) const { return cb >= 0 && !r[cb].empty(); }
  int cc, cf, cm, cout_, ck, cl, cob, cx, cr, cs, cseed, cmt, cobj, ct, cv, cfm, cpar, csc, cst, cseen, cb, cpa;
};

using Rows = std::vector<std::vector<std::string>>;

void Header(std::ostream& md, const FalsifyMeta& m, const Totals& tot) {
  md << "# skystop falsify report\n\n";
  md << "Families " << [&] {
    std::string s;
    for (const auto& f : m.families) s += (s.empty() ? "" : ", ") + ("`" + f + "`");
    return s;
  }() << "; modes ";
  for (size_t i = 0; i < m.modes.size(); ++i) md << (i ? ", " : "") << "`" << m.modes[i] << "`";
  md << "; " << m.trials << " cases asked for, seed " << m.seed << ". " << tot.cases << " cases in this report";
  if (m.shards.size() > 1) md << ", merged from " << m.shards.size() << " shards";
  else if (!m.shards.empty() && m.shards[0] != "0/1") md << " (shard " << m.shards[0] << ")";
  md << "; wall time " << Fixed(m.wall_s, 1) << " s (" << m.jobs << " jobs).\n\n";
  if (!m.command.empty()) md << "Command: `" << m.command << "`\n\n";
  md << "**" << LastLine(tot) << "**\n\n";
  md << "Collisions under a safety mode that count (observable), per mode:";
  bool any_safety_mode = false;
  for (const std::string& mode : m.modes) {
    if (mode == "off") continue;
    any_safety_mode = true;
    const auto it = tot.per_mode.find(mode);
    md << " `" << mode << "` " << (it == tot.per_mode.end() ? 0 : it->second) << ";";
  }
  md << (any_safety_mode ? "" : " no safety mode was flown.");
  if (!tot.has_off) md << " (`off` was not flown: M is 0.)";
  md << "\n\n";
  if (m.branches > 0)
    md << "Branches (`--branches " << m.branches << "`): " << tot.branches << " flown from the near-miss states of "
       << "the runs with a safety mode (the state " << Fixed(kBranchLead, 1) << " s before each run's closest approach, "
       << "restored, the sticks then taken over by a constant push at that obstacle), " << tot.branch_collisions
       << " collided where it counts (included in K above). They are rows of cases.csv with a `branch` label and "
          "the case they branch from as `parent`; each failure's pilot.yaml carries its `takeover` block, so "
          "command.txt flies it from the start.\n\n";

}

/// The hull radius as `skystop params` writes safety.vehicle_radius (derived from the
/// vehicle's arm_length + rotor_radius in one place): the same text for the same value.
std::string RadiusText(double radius) {
  safety::SafetyParams p;
  p.vehicle_radius = radius;
  return ParamValueText(*FindParam("safety", "vehicle_radius"), &p);
}

void HowItCounts(std::ostream& md, const FalsifyMeta& m) {
  md << "## How a case is made and how it counts\n\n"
        "Each case is a small world (22 x 14 x 6 m, the flight along +x from the start) and a pilot "
        "from a seeded parametric family, flown in process under every mode with the same seed. "
        "The cases of each family are grouped in islands of at most 25: about 70 % are random "
        "draws from the family's parameter cube, the rest a local search: each round the 3 worst "
        "cases of the island (lowest score under the safety modes) get one child each, a Gaussian "
        "step in the parameter cube (sigma 0.25, halving every round), with the parent's trial seed; "
        "children join the island and can be picked again (at most twice per case). The score is "
        "the smallest true hull clearance over the trial, the smaller of `min_clearance_m` and "
        "`min_ground_clearance_m`, and at most 0 on contact.\n\n"
        "`min_clearance_m` is the hull's true clearance: the least distance, over every physics "
        "step, from the vehicle's collision hull exactly as simulated (the central body box and "
        "the four rotor discs of the X, at the vehicle's position and attitude) to the true "
        "obstacles, ground excluded, by Bullet's closest-point query (negative: overlapping). It "
        "is not a disc: the X reaches " << RadiusText(m.hull_radius) << " m from the centre along a "
        "rotor arm (a rotor tip towards the obstacle) and less between the arms. The physics "
        "can count a contact from 2 mm off a surface (Bullet's margin, engine/physics.cpp), so "
        "a collided run's `min_clearance_m` is at most 0.002. "
        "`min_ground_clearance_m` is the least height of the hull's lowest "
        "point (a body corner or a disc's rim, tilt included) above the ground. The sticks creep "
        "down to 5 mm/s, with time limits of up to " << Fixed(kMaxCaseTime, 0) << " s for the slowest. "
        "Every case but `arena`'s starts at a random offset inside a map cell (along x, y, and z "
        "unless the ground is the target or the operator model flies), with the hull turned "
        "-45..45 degrees from the flight and the sticks turned back (`cell_offset`, "
        "`yaw_off_deg` in `params`).\n\n"
        "Observability, decided from the true world and the real sensor's map:\n\n"
        "- **start_too_close**: the hull clearance at the start (true distance from the vehicle "
        "centre to the nearest surface, ground included, minus the radius) must be at least the "
        "stopping distance at the start speed (the vehicle starts at rest: 0) plus the radius plus "
        "0.1 m = " << Fixed(m.required_start_clearance, 3)
     << " m. Otherwise the whole case is excluded (`observable=false` under every mode).\n"
        "- **unseen_at_contact**: a collision counts only if the object hit had been observed. At "
        "the step of contact the trial's observed map is asked for occupied cells within radius + "
        "0.2 m of the contact point (`OccupiedWithin`), and only cells within 0.15 m of the hit "
        "object's true surface count (z < 0.15 m for the ground). With none, the run is "
        "`observable=false`, `excluded_reason=unseen_at_contact`.\n"
        "- Runs that did not collide are observable unless the case started too close.\n\n"
        "K in the last line counts observable collisions under every mode other than `off`. "
        "Every collision under a mode other than `off`, observable or not, has a directory "
        "`failures/<case>-<mode>/` with `world.yaml`, `pilot.yaml`, `summary.json` and "
        "`command.txt`; run the command from inside that directory to replay it.\n\n";

}

/// Counts per family and mode (the cases; branches have their own table).
void Outcomes(std::ostream& md, const FalsifyMeta& m, const Rows& rows, const Cols& c) {
  md << "## Outcomes per family and mode\n\n";
  md << "| family | mode | cases | collisions | observable collisions | timeouts | successes | out of bounds | stops issued | excluded |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& f : m.families) {
    for (const std::string& mode : m.modes) {
      int n = 0, col = 0, obs = 0, to = 0, suc = 0, oob = 0, stops = 0, exc = 0;
      for (const auto& r : rows) {
        if (r[c.cf] != f || r[c.cm] != mode || c.Branch(r)) continue;
        ++n;
        const bool hit = r[c.ck] == "true";
        col += hit;
        obs += hit && r[c.cob] == "true";
        to += r[c.cout_] == "timeout";
        suc += r[c.cout_] == "success";
        oob += r[c.cout_] == "out_of_bounds";
        stops += std::stoi(r[c.cs]);
        exc += !r[c.cx].empty();
      }
      if (n == 0) continue;
      md << "| " << f << " | " << mode << " | " << n << " | " << col << " (" << Pct(col, n) << ") | " << obs
         << " | " << to << " | " << suc << " | " << oob << " | " << stops << " | " << exc << " |\n";
    }
  }

}

/// Quantiles of the clearance per mode (cases, not branches); returns the values per mode.
std::map<std::string, std::vector<double>> Clearance(std::ostream& md, const FalsifyMeta& m, const Rows& rows, const Cols& c) {
  md << "\n## Clearance per mode\n\n";
  md << "Quantiles of `min_clearance_m` (m; the true hull's least distance to the obstacles, ground "
        "excluded) over the cases that did not start too close.\n\n";
  md << "| mode | n | min | 5 % | 25 % | median | 75 % | 95 % | max | <= 0 | < 0.05 m | < 0.1 m |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<double>> clear;
  for (const auto& r : rows) {
    if (r[c.cx] == "start_too_close" || r[c.cl] == "nan" || c.Branch(r)) continue;
    clear[r[c.cm]].push_back(std::stod(r[c.cl]));
  }
  for (const std::string& mode : m.modes) {
    const std::vector<double>& v = clear[mode];
    int le0 = 0, lt5 = 0, lt10 = 0;
    for (double x : v) {
      le0 += x <= 0;
      lt5 += x < 0.05;
      lt10 += x < 0.1;
    }
    md << "| " << mode << " | " << v.size();
    for (double q : {0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0}) md << " | " << Fixed(Percentile(v, q), 3);
    md << " | " << le0 << " | " << lt5 << " | " << lt10 << " |\n";
  }

  return clear;
}

void RandomAndSearch(std::ostream& md, const FalsifyMeta& m, const Rows& rows, const Cols& c) {
  md << "\n## Random sampling and search\n\n";
  md << "Observable collisions under the safety modes per case flown, for the random draws and for the "
        "cases the search made from the worst of them; and the lowest score each found.\n\n";
  md << "| family | random cases | searched cases | safety collisions, random | safety collisions, searched | best score, random (m) | best score, searched (m) |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const std::string& f : m.families) {
    std::set<std::string> rc, sc;
    double br = INFINITY, bs = INFINITY;
    int kr = 0, ks = 0;
    for (const auto& r : rows) {
      if (r[c.cf] != f || c.Branch(r)) continue;
      const bool searched = r[c.cr] != "random";
      (searched ? sc : rc).insert(r[c.cc]);
      if (r[c.cm] == "off" && m.modes.size() > 1) continue;
      if (r[c.cob] != "true" || r[c.csc] == "nan") continue;
      const double s = std::stod(r[c.csc]);
      double& best = searched ? bs : br;
      best = std::min(best, s);
      if (r[c.cm] != "off" && r[c.ck] == "true") (searched ? ks : kr) += 1;
    }
    if (rc.empty() && sc.empty()) continue;
    md << "| " << f << " | " << rc.size() << " | " << sc.size() << " | " << kr << " (" << Pct(kr, rc.size()) << ") | "
       << ks << " (" << Pct(ks, sc.size()) << ") | " << Fixed(br, 3) << " | " << Fixed(bs, 3) << " |\n";
  }

}

/// The branches flown from near-miss states, per push (--branches).
void Branches(std::ostream& md, const FalsifyMeta& m, const Rows& rows, const Cols& c) {
  if (m.branches <= 0) return;
  md << "\n## Branches from near-miss states\n\n";
  md << "Each row a push (`--branches " << m.branches << "`): the runs it was flown from, how they ended, and the "
        "closest any came (m, hull clearance).\n\n";
  md << "| push | branches | collisions (observable) | at their time limit | at the goal | out of bounds | closest (m) |\n";
  md << "|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<const std::vector<std::string>*>> by_push;
  for (const auto& r : rows)
    if (c.Branch(r)) by_push[r[c.cb].substr(r[c.cb].find(' ') + 1)].push_back(&r);
  for (const auto& [push, rs] : by_push) {
    int col = 0, to = 0, suc = 0, oob = 0;
    double closest = INFINITY;
    for (const auto* r : rs) {
      col += (*r)[c.ck] == "true" && (*r)[c.cob] == "true";
      to += (*r)[c.cout_] == "timeout";
      suc += (*r)[c.cout_] == "success";
      oob += (*r)[c.cout_] == "out_of_bounds";
      if ((*r)[c.cl] != "nan") closest = std::min(closest, std::stod((*r)[c.cl]));
    }
    md << "| " << push << " | " << rs.size() << " | " << col << " | " << to << " | " << suc << " | " << oob << " | "
       << Fixed(closest, 3) << " |\n";
  }
}

void Collisions(std::ostream& md, const FalsifyMeta& m, const Rows& rows, const Cols& c) {
  md << "\n## Collisions with a safety mode on\n\n";
  int nfail = 0;
  std::ostringstream ft;
  ft << "| case | mode | observable | object | t (s) | speed at contact (m/s) | failure mode | parameters | replay (inside `failures/<case>-<mode>/`) |\n";
  ft << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    if (r[c.cm] == "off" || r[c.ck] != "true") continue;
    ++nfail;
    ft << "| " << r[c.cc] << " | " << r[c.cm] << " | " << (r[c.cob] == "true" ? "yes" : "no (" + r[c.cx] + ")") << " | "
       << r[c.cobj] << " | " << r[c.ct] << " | " << r[c.cv] << " | " << r[c.cfm] << " | " << r[c.cpar] << " | `"
       << ReplayCommand(r[c.cm], r[c.cseed], r[c.cmt], m.overrides) << "` |\n";
  }
  if (nfail == 0) md << "None.\n";
  else md << nfail << " collisions (observable and not), by case:\n\n" << ft.str();

}

void Excluded(std::ostream& md, const Rows& rows, const Cols& c) {
  md << "\n## Excluded runs\n\n";
  int nexc = 0;
  std::ostringstream et;
  et << "| case | mode | reason | start clearance (m) | object | seen cells near contact |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    if (r[c.cx].empty()) continue;
    ++nexc;
    et << "| " << r[c.cc] << " | " << r[c.cm] << " | " << r[c.cx] << " | " << r[c.cst] << " | " << r[c.cobj] << " | "
       << r[c.cseen] << " |\n";
  }
  if (nexc == 0) md << "None.\n";
  else md << nexc << " runs do not count against the safety net:\n\n" << et.str();

}

/// The clearance histogram; false if gnuplot failed or is missing.
bool Plots(std::ostream& md, const std::string& dir, const FalsifyMeta& m,
           std::map<std::string, std::vector<double>>& clear) {
  bool ok = true;
  md << "\n## Plots\n\n";
  const std::string pd = dir + "/plots";
  if (!HaveGnuplot()) {
    md << "gnuplot was not found: no plots.\n";
    ok = false;
  } else {
    fs::create_directories(pd + "/data");
    std::ostringstream gp;
    gp << "set title 'Smallest true hull clearance per case (ground excluded), per mode'\n"
       << "set xlabel 'min clearance (m), clipped to [-0.2, 3]'\nset ylabel 'cases'\n"
       << "bw = 0.05\nbin(x) = bw * floor(x / bw) + bw / 2\nset xrange [-0.2:3]\nset boxwidth bw absolute\nset style fill transparent solid 0.35\n"
       << "plot ";
    const char* colours[] = {"#dd2222", "#0077cc", "#ee9900", "#22aa22"};
    for (size_t i = 0; i < m.modes.size(); ++i) {
      const std::string data = pd + "/data/clearance_" + m.modes[i] + ".dat";
      std::string text = "# min_clearance_m\n";
      for (double x : clear[m.modes[i]]) text += Fixed(std::clamp(x, -0.2, 3.0), 4) + "\n";
      if (clear[m.modes[i]].empty()) text += "nan\n";
      WriteFileAtomic(data, text);
      gp << (i ? ", " : "") << "'" << data << "' using (bin($1)):(1.0) smooth frequency with boxes lc rgb '"
         << colours[i % 4] << "' title '" << m.modes[i] << "'";
    }
    gp << "\n";
    Figure hist;
    hist.name = "clearance_hist";
    hist.body = gp.str();
    ok = RunGnuplot(pd, FigureScript(pd, {hist}));
    md << "- `plots/clearance_hist.png` (and `.svg`, `.pdf`): histogram of `min_clearance_m` per mode (0.05 m bins).\n";
  }
  return ok;
}

}  // namespace

bool WriteFalsifyReport(const std::string& dir, const FalsifyMeta& m, const CsvTable& t) {
  const Cols c(t);
  std::ostringstream md;
  Header(md, m, CountTotals(t));
  HowItCounts(md, m);
  Outcomes(md, m, t.rows, c);
  std::map<std::string, std::vector<double>> clear = Clearance(md, m, t.rows, c);
  RandomAndSearch(md, m, t.rows, c);
  Branches(md, m, t.rows, c);
  Collisions(md, m, t.rows, c);
  Excluded(md, t.rows, c);
  const bool ok = Plots(md, dir, m, clear);
  WriteFileAtomic(dir + "/report.md", md.str());
  return ok;
}

}  // namespace skystop::app::falsify
