// The parameter table (engine/param_table.h): its loaders (defaults, the shipped assets,
// every kind of bad input), the --set overrides, and the files and reference made from it.
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/yaml_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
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
  EXPECT_NE(e.find("expected a mapping of safety parameters"), std::string::npos) << e;
  e = ErrorOf("stratum_fractions: [0.01, 0.09, 0.4, 0.6]\n");
  EXPECT_NE(e.find("field 'stratum_fractions': expected fractions that sum to 1"), std::string::npos) << e;
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;
  EXPECT_THROW(LoadSafetyParams("/nonexistent/safety.yaml"), InputError);
}

TEST(SafetyParams, DefaultsAreThePapers) {
  const safety::SafetyParams p;
  EXPECT_EQ(p.w1, 0.6);
  EXPECT_EQ(p.w2, 0.4);
  EXPECT_EQ(p.w3, 1.2);
  EXPECT_EQ(p.beta, 0.3);
  EXPECT_EQ(p.a_max, 10.0);
  EXPECT_EQ(p.stratum_samples, (std::array<int, 4>{10, 40, 30, 20}));
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The shipped parameter files are what `skystop params --write` makes from the table: a
// default changed in the code changes them, and a test says so.
TEST(ParamTable, ShippedFilesAreTheGeneratedOnes) {
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/assets/vehicle.yaml"), SectionYaml("vehicle"));
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/assets/sensor.yaml"), SectionYaml("sensor"));
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/assets/safety.yaml"), SectionYaml("safety"));
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/assets/pilots/operator.yaml"), SectionYaml("operator"));
}

TEST(ParamTable, EveryDefaultIsInItsRangeAndKeysAreUnique) {
  std::set<std::string> names;
  for (const ParamDecl& d : ParamTable()) {
    EXPECT_TRUE(names.insert(d.Name()).second) << d.Name();
    EXPECT_FALSE(d.meaning.empty()) << d.Name();
    if (!d.derived.empty()) continue;
    // The default, written to a file and read back, is accepted and unchanged (but a
    // fault's "never", inf, which is its off value and not a value one gives).
    const std::string text = ParamDefaultText(d);
    if (d.section == "fault" && text == "inf") continue;
    Overrides o = ParseOverrides({d.Name() + "=" + text}, "--set", d.section == "fault");
    ASSERT_EQ(o.size(), 1u);
    EXPECT_EQ(o[0].value, text) << d.Name();
  }
}

// Sets `d` to a value other than its default (inside its range) through a file of its
// section, and returns the value read back as text.
std::string ReadBackOther(const ParamDecl& d, std::string* other) {
  std::string v;
  switch (d.type) {
    case ParamType::kBool: v = ParamDefaultText(d) == "true" ? "false" : "true"; break;
    case ParamType::kUnsigned: v = "12345"; break;
    case ParamType::kIntList4: v = "[1, 2, 3, 4]"; break;
    case ParamType::kNumberList4: v = "[0.25, 0.25, 0.25, 0.25]"; break;
    default: {
      // A value between the default and the upper end of the range.
      double def = std::stod(ParamDefaultText(d).substr(ParamDefaultText(d)[0] == '[' ? 1 : 0));
      double x = def + 0.25 * (std::min(d.hi, def + 8.0) - def);
      if (d.type == ParamType::kInteger) x = std::floor(x) == def ? def + 1 : std::floor(x);
      if (x > d.hi || x == def) x = d.lo + (d.hi - d.lo) * 0.5;
      if (x == def) x = d.lo + (d.hi - d.lo) * 0.25;
      char b[64];
      std::snprintf(b, sizeof b, "%.6g", x);
      v = b;
      if (d.type == ParamType::kVector3) v = "[" + v + ", " + v + ", " + v + "]";
    }
  }
  *other = v;
  std::string key = d.key, text;
  if (const size_t dot = key.find('.'); dot != std::string::npos)
    text = key.substr(0, dot) + ":\n  " + key.substr(dot + 1) + ": " + v + "\n";
  else
    text = key + ": " + v + "\n";
  const std::string path = Write(d.section + "_one.yaml", (d.section == "operator" ? "type: operator\n" : "") + text);
  if (d.section == "vehicle") { const VehicleParams p = LoadVehicleParams(path); return ParamValueText(d, &p); }
  if (d.section == "sensor") { const SensorParams p = LoadSensorParams(path); return ParamValueText(d, &p); }
  if (d.section == "safety") { const safety::SafetyParams p = LoadSafetyParams(path); return ParamValueText(d, &p); }
  const OperatorParams p = ReadOperatorParams(YamlReader::LoadFile(path), path, {"type"}, {});
  return ParamValueText(d, &p);
}

// "A parameter edited in a YAML file always takes effect or is refused": every file key of
// every section, set to another in-range value, reads back as that value.
TEST(ParamTable, EveryFileKeyTakesEffect) {
  int checked = 0;
  for (const ParamDecl& d : ParamTable()) {
    if (!d.derived.empty() || d.section == "fault") continue;  // faults have no file
    std::string other;
    std::string got;
    try {
      got = ReadBackOther(d, &other);
    } catch (const InputError& e) {
      // Only a cross-field rule may refuse a single in-range value.
      const std::string m = e.what();
      EXPECT_TRUE(m.find("expected less than") != std::string::npos ||
                  m.find("expected more than") != std::string::npos ||
                  m.find("sum to 1") != std::string::npos ||
                  m.find("expected at least") != std::string::npos) << d.Name() << ": " << m;
      continue;
    }
    EXPECT_NE(got, ParamDefaultText(d)) << d.Name() << " set to " << other << " had no effect";
    ++checked;
  }
  EXPECT_GT(checked, 90);
}

TEST(ParamTable, DerivedValuesAreRefusedInFilesAndOverrides) {
  std::string e = ErrorOf("beta: 0.3\nvehicle_radius: 0.5\n");
  EXPECT_NE(e.find("safety_cfg.yaml:2: field 'vehicle_radius': derived"), std::string::npos) << e;
  EXPECT_NE(e.find("arm_length + rotor_radius"), std::string::npos) << e;
  try {
    ParseOverrides({"safety.max_thrust_accel=20"});
    ADD_FAILURE() << "derived override accepted";
  } catch (const InputError& x) {
    EXPECT_NE(std::string(x.what()).find("derived"), std::string::npos) << x.what();
  }
  // And the derivation follows the vehicle.
  VehicleParams v;
  v.arm_length = 0.2;
  safety::SafetyParams s;
  DeriveSafetyFromVehicle(v, &s);
  EXPECT_DOUBLE_EQ(s.vehicle_radius, 0.2 + v.rotor_radius);
}

std::string OverrideError(const std::vector<std::string>& args) {
  try {
    ParseOverrides(args);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Overrides, ParsedValidatedAndCanonical) {
  const Overrides o = ParseOverrides({"safety.beta=0.250", "vehicle.control.max_speed=6",
                                      "operator.speed=2.5", "safety.stratum_samples=[5,5,5,5]"});
  ASSERT_EQ(o.size(), 4u);
  EXPECT_EQ(o[0].Text(), "safety.beta=0.25");
  EXPECT_EQ(o[1].Name(), "vehicle.control.max_speed");
  EXPECT_EQ(o[3].value, "[5, 5, 5, 5]");
  EXPECT_NE(OverrideError({"safety.betta=0.3"}).find("did you mean 'beta'"), std::string::npos);
  EXPECT_NE(OverrideError({"safty.beta=0.3"}).find("unknown section 'safty'"), std::string::npos);
  EXPECT_NE(OverrideError({"safety.beta=abc"}).find("--set safety.beta=abc: field 'safety.beta': expected a number in [0, 100]"), std::string::npos)
      << OverrideError({"safety.beta=abc"});
  EXPECT_NE(OverrideError({"safety.beta=-1"}).find("got '-1'"), std::string::npos);
  EXPECT_NE(OverrideError({"safety.beta"}).find("expected SECTION.KEY=VALUE"), std::string::npos);
  EXPECT_NE(OverrideError({"safety.beta=0.2", "safety.beta=0.3"}).find("set twice"), std::string::npos);
  EXPECT_NE(OverrideError({"sensor.rays=1e9"}).find("an integer in [1, 200000]"), std::string::npos);
  EXPECT_NE(OverrideError({"safety.beta="}).find("expected a value"), std::string::npos);
}

TEST(Overrides, ApplyAfterTheFileAndCrossChecksNameThem) {
  const std::string path = Write("ov.yaml", "beta: 0.5\nduration_min: 0.3\n");
  const safety::SafetyParams p = LoadSafetyParams(path, ParseOverrides({"safety.beta=0.25", "vehicle.mass=2"}));
  EXPECT_EQ(p.beta, 0.25);
  EXPECT_EQ(p.duration_min, 0.3);
  try {
    LoadSafetyParams(path, ParseOverrides({"safety.duration_max=0.25"}));
    ADD_FAILURE() << "duration_max below duration_min accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set safety.duration_max=0.25: field 'safety.duration_max': expected at least duration_min"),
              std::string::npos) << e.what();
  }
}

TEST(ParamTable, NestedKeysAndTheirErrors) {
  const std::string path = Write("veh.yaml", "mass: 1.2\ncontrol:\n  max_tilt_deg: 40\n  kp_pos: 7\n");
  const VehicleParams v = LoadVehicleParams(path);
  EXPECT_EQ(v.mass, 1.2);
  EXPECT_DOUBLE_EQ(v.control.max_tilt, 40 * M_PI / 180);
  EXPECT_EQ(v.control.kp_pos, 7);
  const std::string bad = Write("veh_bad.yaml", "control:\n  kp_poss: 7\n");
  try {
    LoadVehicleParams(bad);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("veh_bad.yaml:2: field 'control.kp_poss': unknown vehicle parameter (did you mean 'control.kp_pos'?)"),
              std::string::npos) << e.what();
  }
}

TEST(ParamTable, ReferenceListsEveryParameter) {
  const std::string md = ParamReferenceMarkdown();
  for (const ParamDecl& d : ParamTable()) EXPECT_NE(md.find("`" + d.Name() + "`"), std::string::npos) << d.Name();
  EXPECT_NE(md.find("| `safety.beta` |  | 0.3 | [0, 100] |"), std::string::npos) << md.substr(0, 2000);
}

// The parameter reference (docs/params.md) is the generated one, so it never drifts from the
// code; and it is the only copy (the README points at it).
TEST(ParamTable, ReferenceDocIsTheGeneratedOne) {
  const std::string doc = ReadText(SKYSTOP_ROOT_DIR "/docs/params.md");
  const std::string begin = "<!-- params:begin -->\n", end = "<!-- params:end -->";
  const size_t b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), ParamReferenceMarkdown())
      << "regenerate docs/params.md's block: build/bin/skystop params --markdown";
  EXPECT_EQ(doc.find(begin, b + 1), std::string::npos) << "a second reference block in docs/params.md";
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/README.md").find(begin), std::string::npos)
      << "the README holds a copy of the reference; it belongs in docs/params.md";
}

}  // namespace
}  // namespace skystop

namespace skystop {
namespace {

// docs/interfaces.md is the contract the code cites; ../shared/spec/interfaces.md is the
// outside checks' copy. They must never disagree (skipped where the shared copy is absent).
TEST(Docs, TheRepositorysContractIsTheSharedOne) {
  const std::string shared = SKYSTOP_ROOT_DIR "/../shared/spec/interfaces.md";
  std::ifstream probe(shared);
  if (!probe) GTEST_SKIP() << "no shared copy at " << shared;
  EXPECT_EQ(ReadText(SKYSTOP_ROOT_DIR "/docs/interfaces.md"), ReadText(shared))
      << "docs/interfaces.md disagrees with ../shared/spec/interfaces.md";
}

}  // namespace
}  // namespace skystop
