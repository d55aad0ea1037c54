#include "engine/safety_config.h"

#include "engine/errors.h"
#include "engine/yaml_reader.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <type_traits>
#include <string>

namespace skystop {
namespace {

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

const char* KindName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "nothing";
    default: return "a scalar";
  }
}

[[noreturn]] void Fail(const std::string& file, const YAML::Node& n, const std::string& field,
                       const std::string& what) {
  throw InputError(InputMessage(file, LineOf(n), field, what));
}

std::string Got(const YAML::Node& n) {
  return n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(KindName(n));
}

template <typename T>
T Scalar(const std::string& file, const YAML::Node& n, const std::string& field,
         const char* expected) {
  if (!n.IsScalar()) Fail(file, n, field, std::string("expected ") + expected + ", got " + Got(n));
  if constexpr (std::is_unsigned_v<T>) {
    if (!n.Scalar().empty() && n.Scalar()[0] == '-')
      Fail(file, n, field, std::string("expected ") + expected + ", got " + Got(n));
  }
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    Fail(file, n, field, std::string("expected ") + expected + ", got " + Got(n));
  }
}

template <typename T, size_t N>
std::array<T, N> List(const std::string& file, const YAML::Node& n, const std::string& field,
                      const char* expected) {
  const std::string what = "expected a list of " + std::to_string(N) + " " + expected;
  if (!n.IsSequence() || n.size() != N) {
    Fail(file, n, field,
         what + ", got " + (n.IsSequence() ? "a list of " + std::to_string(n.size()) : Got(n)));
  }
  std::array<T, N> out;
  for (size_t i = 0; i < N; ++i) out[i] = Scalar<T>(file, n[i], field, expected);
  return out;
}

}  // namespace

safety::SafetyParams LoadSafetyParams(const std::string& path) {
  const YAML::Node root = YamlReader::LoadDocument(path);
  safety::SafetyParams p;
  if (root.IsNull()) {
    // An empty file: every default.
  } else if (!root.IsMap()) {
    Fail(path, root, "", std::string("expected a map of safety parameters, got ") +
                             KindName(root));
  }

  using Setter = std::function<void(const YAML::Node&, const std::string&)>;
  auto num = [&](double* f) {
    return Setter([&, f](const YAML::Node& n, const std::string& k) {
      *f = Scalar<double>(path, n, k, "a number");
    });
  };
  auto boolean = [&](bool* f) {
    return Setter([&, f](const YAML::Node& n, const std::string& k) {
      *f = Scalar<bool>(path, n, k, "true or false");
    });
  };
  auto integer = [&](int* f) {
    return Setter([&, f](const YAML::Node& n, const std::string& k) {
      *f = Scalar<int>(path, n, k, "an integer");
    });
  };
  const std::map<std::string, Setter> fields = {
      {"w1", num(&p.w1)},
      {"w2", num(&p.w2)},
      {"w3", num(&p.w3)},
      {"beta", num(&p.beta)},
      {"speed_floor", num(&p.speed_floor)},
      {"search_radius", num(&p.search_radius)},
      {"k", integer(&p.k)},
      {"always_stop_distance", num(&p.always_stop_distance)},
      {"always_stop_min_proj", num(&p.always_stop_min_proj)},
      {"always_stop_min_speed", num(&p.always_stop_min_speed)},
      {"always_stop_on_path_only", boolean(&p.always_stop_on_path_only)},
      {"path_trigger", boolean(&p.path_trigger)},
      {"path_decel", num(&p.path_decel)},
      {"path_reaction", num(&p.path_reaction)},
      {"path_buffer", num(&p.path_buffer)},
      {"path_buffer_time", num(&p.path_buffer_time)},
      {"grid_behind_min_speed", num(&p.grid_behind_min_speed)},
      {"path_approach", num(&p.path_approach)},
      {"handback_horizon", num(&p.handback_horizon)},
      {"handback_resume_speed", boolean(&p.handback_resume_speed)},
      {"envelope_range", num(&p.envelope_range)},
      {"grid_spacing", num(&p.grid_spacing)},
      {"grid_decel", num(&p.grid_decel)},
      {"grid_margin", num(&p.grid_margin)},
      {"grid_extent_max", num(&p.grid_extent_max)},
      {"grid_z_half_extent", num(&p.grid_z_half_extent)},
      {"grid_discard_behind", boolean(&p.grid_discard_behind)},
      {"escape_q_weight", num(&p.escape_q_weight)},
      {"escape_d_weight", num(&p.escape_d_weight)},
      {"escape_d_reference", num(&p.escape_d_reference)},
      {"escape_f_weight", num(&p.escape_f_weight)},
      {"escape_f_reference", num(&p.escape_f_reference)},
      {"stratum_samples",
       [&](const YAML::Node& n, const std::string& k) {
         p.stratum_samples = List<int, 4>(path, n, k, "integers");
       }},
      {"stratum_fractions",
       [&](const YAML::Node& n, const std::string& k) {
         p.stratum_fractions = List<double, 4>(path, n, k, "numbers");
       }},
      {"a_max", num(&p.a_max)},
      {"j_max", num(&p.j_max)},
      {"max_thrust_accel", num(&p.max_thrust_accel)},
      {"gravity", num(&p.gravity)},
      {"vehicle_radius", num(&p.vehicle_radius)},
      {"collision_margin", num(&p.collision_margin)},
      {"check_spacing", num(&p.check_spacing)},
      {"feasibility_samples", integer(&p.feasibility_samples)},
      {"duration_nominal_factor", num(&p.duration_nominal_factor)},
      {"duration_ratio", num(&p.duration_ratio)},
      {"duration_steps", integer(&p.duration_steps)},
      {"duration_refine", integer(&p.duration_refine)},
      {"plan_from_jerk", boolean(&p.plan_from_jerk)},
      {"duration_min", num(&p.duration_min)},
      {"duration_max", num(&p.duration_max)},
      {"fallback_duration_min", num(&p.fallback_duration_min)},
      {"fallback_duration_max", num(&p.fallback_duration_max)},
      {"fallback_steps", integer(&p.fallback_steps)},
      {"neutral_threshold", num(&p.neutral_threshold)},
      {"limiter_max_accel", num(&p.limiter_max_accel)},
      {"limiter_max_jerk", num(&p.limiter_max_jerk)},
      {"limiter_delay", num(&p.limiter_delay)},
      {"limiter_extra_distance", num(&p.limiter_extra_distance)},
      {"limiter_range", num(&p.limiter_range)},
      {"limiter_azimuth_bins", integer(&p.limiter_azimuth_bins)},
      {"limiter_slab_half_height", num(&p.limiter_slab_half_height)},
      {"limiter_column_radius", num(&p.limiter_column_radius)},
      {"seed",
       [&](const YAML::Node& n, const std::string& k) {
         p.seed = Scalar<uint64_t>(path, n, k, "a non-negative integer");
       }},
  };

  std::map<std::string, int> key_line;
  if (root.IsMap()) {
    for (const auto& kv : root) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      auto it = fields.find(key);
      if (it == fields.end()) {
        Fail(path, kv.first, key, "unknown key (see assets/safety.yaml for the keys)");
      }
      it->second(kv.second, key);
      key_line[key] = LineOf(kv.second);
    }
  }

  const std::string bad = p.Check();
  if (!bad.empty()) {
    // "field 'NAME': what" -> the file's key NAME (up to '[' or ' ') and its line.
    std::string name, what = bad;
    const std::string pre = "field '";
    if (bad.rfind(pre, 0) == 0) {
      const size_t end = bad.find("': ", pre.size());
      if (end != std::string::npos) {
        name = bad.substr(pre.size(), end - pre.size());
        what = bad.substr(end + 3);
      }
    }
    const std::string key = name.substr(0, name.find_first_of("[ "));
    auto it = key_line.find(key);
    throw InputError(InputMessage(path, it == key_line.end() ? 0 : it->second, name, what));
  }
  return p;
}

}  // namespace skystop
