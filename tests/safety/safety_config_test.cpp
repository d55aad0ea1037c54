// LoadSafetyParams: defaults, the shipped asset, and every kind of bad input.
#include "engine/errors.h"
#include "engine/safety_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace skystop {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The InputError message for `text`, or "" when it loads.
std::string ErrorOf(const std::string& text) {
  const std::string path = Write("safety_cfg.yaml", text);
  try {
    LoadSafetyParams(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LoadSafetyParams, ShippedAssetHoldsTheDefaults) {
  const safety::SafetyParams p = LoadSafetyParams(SKYSTOP_ROOT_DIR "/assets/safety.yaml");
  const safety::SafetyParams d;
  EXPECT_EQ(p.w1, d.w1);
  EXPECT_EQ(p.beta, d.beta);
  EXPECT_EQ(p.max_thrust_accel, d.max_thrust_accel);
  EXPECT_EQ(p.stratum_samples, d.stratum_samples);
  EXPECT_EQ(p.stratum_fractions, d.stratum_fractions);
  EXPECT_EQ(p.limiter_azimuth_bins, d.limiter_azimuth_bins);
  EXPECT_EQ(p.grid_discard_behind, d.grid_discard_behind);
  EXPECT_EQ(p.seed, d.seed);
}

TEST(LoadSafetyParams, EveryFieldIsOptional) {
  const safety::SafetyParams p = LoadSafetyParams(Write("partial.yaml", "beta: 0.5\nk: 10\n"));
  EXPECT_EQ(p.beta, 0.5);
  EXPECT_EQ(p.k, 10);
  EXPECT_EQ(p.w1, 0.6);
  EXPECT_EQ(LoadSafetyParams(Write("empty.yaml", "")).w2, 0.4);
}

TEST(LoadSafetyParams, NaNBetaNamesTheFieldAndLine) {
  const std::string e = ErrorOf("w1: 0.6\nbeta: .nan\n");
  EXPECT_NE(e.find("safety_cfg.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("field 'beta'"), std::string::npos) << e;
}

TEST(LoadSafetyParams, NegativeWeightNamesTheField) {
  const std::string e = ErrorOf("w3: -1.0\n");
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;
  EXPECT_NE(e.find("field 'w3'"), std::string::npos) << e;
}

TEST(LoadSafetyParams, UnknownKeysWrongTypesAndSyntaxErrors) {
  std::string e = ErrorOf("w1: 0.6\nbetta: 0.3\n");
  EXPECT_NE(e.find(":2:"), std::string::npos) << e;
  EXPECT_NE(e.find("'betta'"), std::string::npos) << e;
  e = ErrorOf("k: 2.5\n");
  EXPECT_NE(e.find("field 'k'"), std::string::npos) << e;
  e = ErrorOf("w1: fast\n");
  EXPECT_NE(e.find("field 'w1': expected a number"), std::string::npos) << e;
  e = ErrorOf("stratum_samples: [10, 40, 30]\n");
  EXPECT_NE(e.find("field 'stratum_samples'"), std::string::npos) << e;
  e = ErrorOf("grid_discard_behind: 3\n");
  EXPECT_NE(e.find("field 'grid_discard_behind'"), std::string::npos) << e;
  e = ErrorOf("seed: -4\n");
  EXPECT_NE(e.find("field 'seed'"), std::string::npos) << e;
  e = ErrorOf("w1: [1, 2\nw2: 3\n");
  EXPECT_NE(e.find("safety_cfg.yaml:"), std::string::npos) << e;
  EXPECT_FALSE(e.empty());
  e = ErrorOf("- 1\n- 2\n");
  EXPECT_NE(e.find("expected a map"), std::string::npos) << e;
  e = ErrorOf("stratum_fractions: [0.01, 0.09, 0.4, 0.6]\n");
  EXPECT_NE(e.find("field 'stratum_fractions (sum)'"), std::string::npos) << e;
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;
  EXPECT_THROW(LoadSafetyParams("/nonexistent/safety.yaml"), InputError);
}

}  // namespace
}  // namespace skystop
