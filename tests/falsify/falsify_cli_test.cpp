// `skystop falsify` end to end with the real binary (interfaces.md section 7): the files are
// there and add up, the last line says what cases.csv says, the same seed gives the same
// cases.csv whatever --jobs, shards merged by --merge equal the unsharded run, a failure
// directory's command.txt replays its summary.json byte for byte (but plan_time_us), and
// bad input exits 2 leaving nothing behind.
#include "cli_util.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <map>
#include <regex>
#include <set>

namespace {

using namespace skystop_test;


std::string LastLine(const std::string& out) {
  std::istringstream in(out);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

Result Falsify(std::vector<std::string> args) {
  args.insert(args.begin(), "falsify");
  return RunSkystop(args);
}

// A small campaign: 16 cases of two families, both modes.
const std::vector<std::string> kSmall = {"--families", "deadend,pole", "--trials", "16", "--seed", "3", "--quiet"};

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& extra) {
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(FalsifyCli, FilesArePresentAndTheLastLineCountsWhatCasesCsvSays) {
  TempDir d;
  const std::string out = d.path() + "/f";
  const Result r = Falsify(With(kSmall, {"--jobs", "2", "--out", out}));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"cases.csv", "report.md", "falsify.json", "failures", "plots/clearance_hist.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const Csv c = ReadCsv(out + "/cases.csv");
  for (const char* col : {"case", "family", "seed", "mode", "outcome", "collided", "min_clearance_m", "observable",
                          "excluded_reason", "parent", "stops_issued", "time_s", "collision_object", "params"})
    EXPECT_GE(c.Col(col), 0) << "cases.csv lacks " << col;
  ASSERT_EQ(c.rows.size(), 32u);  // 16 cases x 2 modes
  std::set<std::string> cases, off_collides, searched;
  int k = 0;
  for (const auto& row : c.rows) {
    cases.insert(row[c.Col("case")]);
    const bool collided = row[c.Col("collided")] == "true";
    if (row[c.Col("mode")] == "off" && collided) off_collides.insert(row[c.Col("case")]);
    if (row[c.Col("mode")] != "off" && collided) {
      k += row[c.Col("observable")] == "true";
      const std::string dir = out + "/failures/" + row[c.Col("case")] + "-" + row[c.Col("mode")];
      for (const char* f : {"world.yaml", "pilot.yaml", "summary.json", "command.txt"})
        EXPECT_TRUE(fs::exists(dir + "/" + f)) << dir << "/" << f;
    }
    if (!row[c.Col("parent")].empty()) {
      searched.insert(row[c.Col("case")]);
      EXPECT_EQ(cases.count(row[c.Col("parent")]), 1u) << "a parent is an earlier case of the campaign";
    }
    EXPECT_EQ(row[c.Col("observable")] == "false", !row[c.Col("excluded_reason")].empty());
  }
  EXPECT_EQ(cases.size(), 16u);
  EXPECT_FALSE(searched.empty()) << "the search made no cases";
  for (const std::string& s : searched) EXPECT_EQ(cases.count(s), 1u);
  const std::string expected = "falsify: 16 cases, " + std::to_string(off_collides.size()) + " where off collides, " +
                               std::to_string(k) + " collisions with safety on (observable)";
  EXPECT_EQ(LastLine(r.out), expected);
  const std::string md = Slurp(out + "/report.md");
  for (const char* section : {"## Outcomes per family and mode", "## Clearance per mode", "## Collisions with a safety mode on",
                              "## Excluded runs", "start_too_close", "unseen_at_contact", "wall time"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  for (const auto& row : c.rows)
    EXPECT_TRUE(row[c.Col("family")] == "deadend" || row[c.Col("family")] == "pole") << "only the families asked for";
}

TEST(FalsifyCli, TheSameSeedGivesTheSameCasesCsvWhateverTheJobsAndShardsMergeToIt) {
  TempDir d;
  const std::vector<std::string> common = {"--families", "wall,hidden,pole", "--trials", "9", "--seed", "8", "--quiet"};
  const Result j1 = Falsify(With(common, {"--jobs", "1", "--out", d.path() + "/j1"}));
  ASSERT_EQ(j1.code, 0) << j1.err;
  ASSERT_EQ(Falsify(With(common, {"--jobs", "2", "--out", d.path() + "/j2"})).code, 0);
  const std::string whole = Slurp(d.path() + "/j1/cases.csv");
  EXPECT_EQ(whole, Slurp(d.path() + "/j2/cases.csv"));
  // Family order on the command line does not matter.
  ASSERT_EQ(Falsify({"--families", "pole,hidden,wall", "--trials", "9", "--seed", "8", "--quiet", "--jobs", "2",
                     "--out", d.path() + "/order"}).code, 0);
  EXPECT_EQ(whole, Slurp(d.path() + "/order/cases.csv"));

  ASSERT_EQ(Falsify(With(common, {"--shard", "0/2", "--jobs", "2", "--out", d.path() + "/s0"})).code, 0);
  ASSERT_EQ(Falsify(With(common, {"--shard", "1/2", "--jobs", "2", "--out", d.path() + "/s1"})).code, 0);
  const size_t n0 = ReadCsv(d.path() + "/s0/cases.csv").rows.size(), n1 = ReadCsv(d.path() + "/s1/cases.csv").rows.size();
  EXPECT_GT(n0, 0u);
  EXPECT_GT(n1, 0u);
  EXPECT_EQ(n0 + n1, ReadCsv(d.path() + "/j1/cases.csv").rows.size());
  const Result m = Falsify({"--merge", d.path() + "/s1", d.path() + "/s0", "--out", d.path() + "/merged"});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Slurp(d.path() + "/merged/cases.csv"), whole);
  EXPECT_EQ(LastLine(m.out), LastLine(j1.out));
  for (const auto& e : fs::directory_iterator(d.path() + "/j1/failures"))
    EXPECT_TRUE(fs::exists(d.path() + "/merged/failures/" + e.path().filename().string())) << e.path();
  EXPECT_NE(Slurp(d.path() + "/merged/report.md").find("merged from 2 shards"), std::string::npos);
  // Merging the same shard twice, or parts of different campaigns, is refused.
  const Result dup = Falsify({"--merge", d.path() + "/s0", d.path() + "/s0", "--out", d.path() + "/dup"});
  EXPECT_EQ(dup.code, 2);
  EXPECT_FALSE(fs::exists(d.path() + "/dup"));
  const Result mixed = Falsify({"--merge", d.path() + "/s0", d.path() + "/j1", "--out", d.path() + "/mixed"});
  EXPECT_EQ(mixed.code, 2) << "s0 and j1 both hold the islands of shard 0";
  EXPECT_FALSE(fs::exists(d.path() + "/mixed"));
}

// Runs a failure's command.txt inside its directory, with the binary for `skystop`.
Result Replay(const std::string& dir) {
  std::string cmd = Slurp(dir + "/command.txt");
  while (!cmd.empty() && (cmd.back() == '\n' || cmd.back() == '\r')) cmd.pop_back();
  EXPECT_EQ(cmd.rfind("skystop run ", 0), 0u) << cmd;
  EXPECT_EQ(cmd.find('\n'), std::string::npos) << "one line";
  TempDir io;
  const std::string line = "cd " + Quote(dir) + " && " + Quote(SKYSTOP_BINARY) + cmd.substr(7) + " >" +
                           Quote(io.path() + "/out") + " 2>" + Quote(io.path() + "/err");
  const int st = std::system(line.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = Slurp(io.path() + "/out");
  r.err = Slurp(io.path() + "/err");
  return r;
}

std::string WithoutClock(std::string s) {
  return std::regex_replace(s, std::regex("\"plan_time_us\": ?[0-9]+"), "\"plan_time_us\": 0");
}

// Every failure directory replays its summary byte for byte. With the safety net closed
// there are no collisions with safety on to replay, so the campaign also records the
// collisions with safety off (--record-off): the same writer, the same command line.
TEST(FalsifyCli, EveryFailureDirectoryReplaysItsSummaryByteForByte) {
  TempDir d;
  const std::string out = d.path() + "/f";
  const Result r = Falsify({"--families", "pole", "--modes", "off,on", "--record-off", "--trials", "8",
                            "--seed", "4", "--quiet", "--jobs", "2", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<fs::path> failures;
  for (const auto& e : fs::directory_iterator(out + "/failures")) failures.push_back(e.path());
  ASSERT_FALSE(failures.empty()) << "no collision even with safety off in this campaign";
  std::sort(failures.begin(), failures.end());
  if (failures.size() > 3) failures.resize(3);
  for (const fs::path& f : failures) {
    SCOPED_TRACE(f.string());
    const Result rep = Replay(f.string());
    ASSERT_EQ(rep.code, 0) << rep.err;
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(rep.out);
    EXPECT_TRUE(j.at("collided").get<bool>());
    EXPECT_EQ(WithoutClock(j.dump(2) + "\n"), WithoutClock(Slurp(f.string() + "/summary.json")));
  }
}

TEST(FalsifyCli, BranchesAreRowsOfTheirOwnAndTheCaseCountStaysTheCampaigns) {
  TempDir d;
  const std::string out = d.path() + "/b";
  const Result r = Falsify(With(kSmall, {"--branches", "2", "--out", out}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(LastLine(r.out).rfind("falsify: 16 cases, ", 0), 0u) << LastLine(r.out);
  const Csv t = ReadCsv(out + "/cases.csv");
  const int cc = t.Col("case"), cm = t.Col("mode"), cb = t.Col("branch"), cp = t.Col("parent");
  ASSERT_GE(cb, 0);
  std::set<std::string> cases;
  for (const auto& row : t.rows)
    if (row[cb].empty()) cases.insert(row[cc]);
  EXPECT_EQ(cases.size(), 16u);
  int branches = 0;
  for (const auto& row : t.rows) {
    if (row[cb].empty()) continue;
    ++branches;
    EXPECT_NE(row[cm], "off");
    EXPECT_TRUE(cases.count(row[cp])) << row[cc] << " branches from " << row[cp];
    EXPECT_EQ(row[cc].rfind(row[cp] + "-b", 0), 0u) << row[cc];
  }
  EXPECT_GE(branches, 2) << "no run came near an obstacle";
  EXPECT_EQ(branches % 2, 0);
  EXPECT_NE(Slurp(out + "/report.md").find("Branches (`--branches 2`)"), std::string::npos);
}

TEST(FalsifyCli, BadInputExitsTwoNamingTheFlagAndLeavesNothingBehind) {
  TempDir d;
  const std::string out = d.path() + "/never";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--families", "pole,volcano"}, "--families"},
      {{"--families", "pole,pole"}, "--families"},
      {{"--modes", "off,sometimes"}, "--modes"},
      {{"--trials", "0"}, "--trials"},
      {{"--jobs", "0"}, "--jobs"},
      {{"--shard", "2/2"}, "--shard"},
      {{"--shard", "x"}, "--shard"},
      {{"--seed", "-1"}, "--seed"},
      // The cases draw their own pilots: an operator.* override was an internal error
      // (exit 1) from the first scripted case.
      {{"--set", "operator.speed=6"}, "operator.speed"},
  };
  for (const auto& [args, flag] : cases) {
    std::vector<std::string> a = {"--trials", "1", "--out", out};
    a.insert(a.end(), args.begin(), args.end());
    if (args[0] == "--trials") a = {"--out", out, "--trials", "0"};
    ExpectBadInput(Falsify(a), {flag});
    EXPECT_FALSE(fs::exists(out)) << "left " << out << " behind for " << args[0];
  }
  ExpectBadInput(Falsify({"--trials", "1", "--out", d.path() + "/no/such/parent/out"}), {"--out", "parent"});
  EXPECT_FALSE(fs::exists(d.path() + "/no"));
  ExpectBadInput(Falsify({"--merge", d.path(), "--out", d.path() + "/m"}), {"falsify.json"});
  EXPECT_FALSE(fs::exists(d.path() + "/m"));
  ExpectBadInput(Falsify({"--merge", d.path(), "--trials", "3", "--out", d.path() + "/m"}), {"--merge", "--trials"});
  const Result unknown = Falsify({"--out", out, "--no-such-flag"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(FalsifyCli, HelpNamesTheFamiliesAndGivesAnExample) {
  const Result r = Falsify({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"--families", "--modes", "--trials", "--seed", "--jobs", "--shard", "--quiet", "--out",
                        "--merge", "pole", "ceiling_floor", "arena", "Example", "skystop falsify --trials"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

}  // namespace
