// SafetyParams::Check names the first bad field.
#include "safety/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace skystop::safety {
namespace {

TEST(SafetyParams, DefaultsAreValidAndThePapers) {
  const SafetyParams p;
  EXPECT_EQ(p.Check(), "");
  EXPECT_EQ(p.w1, 0.6);
  EXPECT_EQ(p.w2, 0.4);
  EXPECT_EQ(p.w3, 1.2);
  EXPECT_EQ(p.beta, 0.3);
  EXPECT_EQ(p.a_max, 10.0);
  EXPECT_EQ(p.stratum_samples, (std::array<int, 4>{10, 40, 30, 20}));
}

TEST(SafetyParams, RejectsNaNAndNegatives) {
  SafetyParams p;
  p.beta = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(p.Check().rfind("field 'beta': expected", 0), 0u) << p.Check();
  p = SafetyParams();
  p.w2 = -0.1;
  EXPECT_EQ(p.Check().rfind("field 'w2': expected a finite number >= 0, got -0.1", 0), 0u)
      << p.Check();
  p = SafetyParams();
  p.w1 = 0.0;
  EXPECT_NE(p.Check().find("'w1'"), std::string::npos);
  p = SafetyParams();
  p.k = -1;
  EXPECT_NE(p.Check().find("'k'"), std::string::npos);
  p = SafetyParams();
  p.vehicle_radius = std::numeric_limits<double>::infinity();
  EXPECT_NE(p.Check().find("'vehicle_radius'"), std::string::npos);
  p = SafetyParams();
  p.stratum_fractions[3] = 0.6;
  EXPECT_NE(p.Check().find("'stratum_fractions (sum)'"), std::string::npos);
  p = SafetyParams();
  p.duration_max = 0.1;  // below duration_min
  EXPECT_NE(p.Check().find("'duration_max'"), std::string::npos);
}

TEST(SafetyParams, FirstBadFieldWins) {
  SafetyParams p;
  p.w3 = -1;
  p.a_max = -1;
  EXPECT_NE(p.Check().find("'w3'"), std::string::npos);
}

}  // namespace
}  // namespace skystop::safety
