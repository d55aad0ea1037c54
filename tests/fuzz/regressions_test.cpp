// Every input that ever crashed a reader (tests/fuzz/regressions/<target>/), run through its
// harness as an ordinary test in every build: it must be refused or accepted, never crash.
#include "tests/fuzz/harnesses.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace skystop::fuzz {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryRecordedInputIsHandled) {
  int files = 0;
  for (const Target& t : Targets()) {
    const fs::path dir = fs::path(SKYSTOP_FUZZ_REGRESSIONS) / t.name;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string data = ss.str();
      SCOPED_TRACE(e.path().string());
      EXPECT_NO_THROW(t.run(reinterpret_cast<const uint8_t*>(data.data()), data.size()));
      ++files;
    }
  }
  EXPECT_GT(files, 0) << "no regression inputs under " << SKYSTOP_FUZZ_REGRESSIONS;
}

}  // namespace
}  // namespace skystop::fuzz
