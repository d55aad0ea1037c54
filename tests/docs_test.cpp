// The documents hold together: every relative link in the README, the changelog and the pages
// of docs/ points at a file of the repository; every document the code names exists, with the
// section it names; the README's test command is the one CI runs, and both commands open the
// README, which stays a door (at most 200 lines) to docs/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
const fs::path kRoot = SKYSTOP_ROOT_DIR;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The Markdown files a reader opens: the README, the changelog, docs/ and the per-module
/// READMEs.
std::vector<fs::path> MarkdownFiles() {
  std::vector<fs::path> out = {kRoot / "README.md", kRoot / "CHANGELOG.md", kRoot / "safety/README.md"};
  for (const auto& e : fs::directory_iterator(kRoot / "docs"))
    if (e.path().extension() == ".md") out.push_back(e.path());
  return out;
}

/// The headings of a Markdown file (outside code blocks), without their #s.
std::vector<std::string> Headings(const fs::path& md) {
  std::vector<std::string> out;
  bool fenced = false;
  for (const std::string& line : Lines(ReadText(md))) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    const size_t hashes = line.find_first_not_of('#');
    if (!fenced && hashes != std::string::npos && hashes > 0 && line[hashes] == ' ')
      out.push_back(line.substr(hashes + 1));
  }
  return out;
}

TEST(Docs, EveryRelativeLinkPointsAtAFileOfTheRepository) {
  const std::regex link(R"(\]\(([^)\s]+)\))");
  int links = 0;
  for (const fs::path& md : MarkdownFiles()) {
    ASSERT_TRUE(fs::is_regular_file(md)) << md;
    const std::string text = ReadText(md);
    for (std::sregex_iterator it(text.begin(), text.end(), link), end; it != end; ++it) {
      std::string target = (*it)[1];
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 || target[0] == '#') continue;
      target = target.substr(0, target.find('#'));
      ++links;
      EXPECT_TRUE(fs::exists(md.parent_path() / target))
          << fs::relative(md, kRoot).string() << " links to " << target << ", which is not there";
    }
  }
  EXPECT_GT(links, 20) << "the README and docs/ link to each other";
}

// A pointer in the code to a document ("see docs/design.md, \"How a stop is decided\"") names a
// file that exists and, when it quotes a section, a heading of that file.
TEST(Docs, EveryDocumentTheCodeNamesExistsWithTheSectionItNames) {
  const std::regex name(R"((docs/[A-Za-z0-9_-]+|[a-z]+/README|CHANGELOG)\.md)");
  const std::regex section(R"((?:'s)?(?:,| \()\s*\"([^\"\n]+)\")");
  const std::vector<std::string> exts = {".h", ".cpp", ".py", ".sh", ".txt", ".yaml", ".gp", ""};
  int refs = 0;
  std::vector<fs::path> files = {kRoot / "CMakeLists.txt"};
  for (const char* dir : {"app", "engine", "safety", "tests", "scripts", "examples", ".ci", "assets"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
      const std::string rel = fs::relative(e.path(), kRoot).string();
      if (!e.is_regular_file() || rel.rfind("tests/data", 0) == 0 || rel.rfind("tests/fuzz/regressions", 0) == 0)
        continue;
      if (std::find(exts.begin(), exts.end(), e.path().extension().string()) != exts.end())
        files.push_back(e.path());
    }
  auto is_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '/'; };
  for (const fs::path& f : files) {
    const std::string text = ReadText(f);
    const std::string rel = fs::relative(f, kRoot).string();
    for (size_t at = text.find(".md"); at != std::string::npos; at = text.find(".md", at + 3)) {
      size_t from = at;
      while (from > 0 && is_name(text[from - 1])) --from;
      while (from < at && text[from] == '/') ++from;  // SKYSTOP_ROOT_DIR "/docs/..."
      const std::string doc = text.substr(from, at + 3 - from);
      if (!std::regex_match(doc, name)) continue;
      ++refs;
      if (!fs::is_regular_file(kRoot / doc)) {
        ADD_FAILURE() << rel << " names " << doc << ", which is not there";
        continue;
      }
      std::smatch m;
      const std::string after = text.substr(at + 3, 120);
      if (!std::regex_search(after, m, section, std::regex_constants::match_continuous)) continue;
      bool found = false;
      for (const std::string& h : Headings(kRoot / doc)) found = found || h.find(m[1].str()) != std::string::npos;
      EXPECT_TRUE(found) << rel << " names the section \"" << m[1] << "\" of " << doc << ", which has none";
    }
  }
  EXPECT_GT(refs, 10) << "the code points at its documents";
}

// .ci/run runs the README's test command word for word; the README opens with its two commands
// (the main job, then the test suite) and stays a door of at most 200 lines.
TEST(Docs, TheReadmeOpensWithBothCommandsAndCIRunsItsTestCommand) {
  const std::vector<std::string> readme = Lines(ReadText(kRoot / "README.md"));
  std::vector<std::string> commands;  // the command lines of the code blocks before the first "## "
  bool fenced = false;
  for (const std::string& line : readme) {
    if (line.rfind("## ", 0) == 0) break;
    if (line.rfind("```", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    if (fenced && !line.empty() && line[0] != '#') commands.push_back(line);
  }
  ASSERT_EQ(commands.size(), 2u) << "the README opens with two commands";
  EXPECT_EQ(commands[0].rfind("bash scripts/bootstrap && build/bin/skystop run ", 0), 0u) << commands[0];
  EXPECT_EQ(commands[1].rfind("bash scripts/bootstrap && ctest --test-dir build", 0), 0u) << commands[1];
  const std::vector<std::string> ci = Lines(ReadText(kRoot / ".ci/run"));
  EXPECT_NE(std::find(ci.begin(), ci.end(), commands[1]), ci.end())
      << ".ci/run does not run the README's test command:\n" << commands[1];
  EXPECT_LE(readme.size(), 200u) << "the README is a door; the rest belongs in docs/";
}

}  // namespace
