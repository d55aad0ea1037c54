// Loaders for the vehicle and sensor parameter files under assets/.
#include "engine/errors.h"
#include "engine/sensor.h"
#include "engine/vehicle.h"
#include "engine/yaml_reader.h"

#include <cmath>

namespace skystop {

VehicleParams LoadVehicleParams(const std::string& file) {
  const YamlReader r(YamlReader::LoadFile(file), file);
  r.RequireKeys({"mass", "inertia", "arm_length", "rotor_radius", "body_size_xy", "body_height",
                 "rotor_height", "rotor_z", "thrust_to_weight", "max_rotor_speed",
                 "min_rotor_speed", "drag_torque_ratio", "motor_time_constant", "linear_drag",
                 "physics_rate_hz", "control", "teleop"});
  VehicleParams p;
  // Every physical figure within [1e-6, 1e4] of its SI unit: 1e300 gave NaN physics and
  // null fields in the summary.
  auto pos = [&](const char* k, double* v) {
    if (!r.Has(k)) return;
    *v = r.PositiveNumber(k);
    if (*v < 1e-6 || *v > 1e4) r.Fail(k, "expected a number in [1e-06, 10000]");
  };
  pos("mass", &p.mass);
  if (r.Has("inertia")) {
    p.inertia = r.Vector("inertia", 3).head<3>();
    if ((p.inertia.array() < 1e-8).any() || (p.inertia.array() > 1e4).any())
      r.Fail("inertia", "expected three moments in [1e-08, 10000] kg m^2");
  }
  pos("arm_length", &p.arm_length);
  pos("rotor_radius", &p.rotor_radius);
  pos("body_size_xy", &p.body_size_xy);
  pos("body_height", &p.body_height);
  pos("rotor_height", &p.rotor_height);
  p.rotor_z = r.Number("rotor_z", p.rotor_z);
  if (std::abs(p.rotor_z) > 10) r.Fail("rotor_z", "expected a number in [-10, 10] m");
  pos("thrust_to_weight", &p.thrust_to_weight);
  if (p.thrust_to_weight <= 1.05) r.Fail("thrust_to_weight", "expected more than 1.05 (it must hover)");
  pos("max_rotor_speed", &p.max_rotor_speed);
  p.min_rotor_speed = r.NonNegative("min_rotor_speed", p.min_rotor_speed);
  if (p.min_rotor_speed >= p.max_rotor_speed) r.Fail("min_rotor_speed", "expected less than max_rotor_speed");
  p.drag_torque_ratio = r.NonNegative("drag_torque_ratio", p.drag_torque_ratio);
  if (p.drag_torque_ratio > 10) r.Fail("drag_torque_ratio", "expected a number in [0, 10] m");
  pos("motor_time_constant", &p.motor_time_constant);
  if (r.Has("linear_drag")) {
    p.linear_drag = r.Vector("linear_drag", 3).head<3>();
    if ((p.linear_drag.array() < 0).any() || (p.linear_drag.array() > 1e4).any())
      r.Fail("linear_drag", "expected three numbers in [0, 10000]");
  }
  pos("physics_rate_hz", &p.physics_rate_hz);
  if (p.physics_rate_hz < 250 || p.physics_rate_hz > 5000)
    r.Fail("physics_rate_hz", "expected 250 to 5000 Hz");
  if (r.Has("control")) {
    const YamlReader c = r.Child("control");
    c.RequireKeys({"kp_pos", "kv_vel", "att_bandwidth", "yaw_bandwidth", "att_damping",
                   "max_tilt_deg", "max_speed", "max_accel_xy", "max_accel_z",
                   "velocity_time_constant", "max_yaw_rate_deg", "leash"});
    ControlParams& k = p.control;
    auto cp = [&](const char* key, double* v) {
      if (!c.Has(key)) return;
      *v = c.PositiveNumber(key);
      if (*v < 1e-6 || *v > 1e4) c.Fail(key, "expected a number in [1e-06, 10000]");
    };
    cp("kp_pos", &k.kp_pos);
    cp("kv_vel", &k.kv_vel);
    cp("att_bandwidth", &k.att_bandwidth);
    cp("yaw_bandwidth", &k.yaw_bandwidth);
    cp("att_damping", &k.att_damping);
    if (c.Has("max_tilt_deg")) {
      k.max_tilt = c.PositiveNumber("max_tilt_deg") * M_PI / 180;
      if (k.max_tilt >= M_PI / 2 * 0.95) c.Fail("max_tilt_deg", "expected less than 85 degrees");
    }
    cp("max_speed", &k.max_speed);
    cp("max_accel_xy", &k.max_accel_xy);
    cp("max_accel_z", &k.max_accel_z);
    cp("velocity_time_constant", &k.velocity_time_constant);
    if (c.Has("max_yaw_rate_deg")) k.max_yaw_rate = c.PositiveNumber("max_yaw_rate_deg") * M_PI / 180;
    cp("leash", &k.leash);
  }
  if (r.Has("teleop")) {
    const YamlReader t = r.Child("teleop");
    t.RequireKeys({"forward_speed", "lateral_speed", "vertical_speed", "yaw_rate_deg"});
    TeleopParams& tp = p.teleop;
    if (t.Has("forward_speed")) tp.forward_speed = t.PositiveNumber("forward_speed");
    if (t.Has("lateral_speed")) tp.lateral_speed = t.PositiveNumber("lateral_speed");
    if (t.Has("vertical_speed")) tp.vertical_speed = t.PositiveNumber("vertical_speed");
    if (t.Has("yaw_rate_deg")) tp.yaw_rate = t.PositiveNumber("yaw_rate_deg") * M_PI / 180;
  }
  return p;
}

SensorParams LoadSensorParams(const std::string& file) {
  const YamlReader r(YamlReader::LoadFile(file), file);
  r.RequireKeys({"rays", "elevation_min_deg", "elevation_max_deg", "range", "min_range",
                 "rate_hz", "range_noise", "dropout", "map_resolution", "carve_range",
                 "eager_octree"});
  SensorParams p;
  p.rays = static_cast<int>(r.Integer("rays", p.rays));
  if (p.rays < 1 || p.rays > 200000) r.Fail("rays", "expected 1 to 200000 rays");
  p.elevation_min_deg = r.Number("elevation_min_deg", p.elevation_min_deg);
  p.elevation_max_deg = r.Number("elevation_max_deg", p.elevation_max_deg);
  if (p.elevation_min_deg < -90 || p.elevation_max_deg > 90 ||
      p.elevation_min_deg >= p.elevation_max_deg)
    r.Fail("elevation_max_deg", "expected -90 <= elevation_min_deg < elevation_max_deg <= 90");
  if (r.Has("range")) p.range = r.PositiveNumber("range");
  p.min_range = r.NonNegative("min_range", p.min_range);
  if (p.min_range >= p.range) r.Fail("min_range", "expected less than range");
  if (r.Has("rate_hz")) p.rate_hz = r.PositiveNumber("rate_hz");
  if (p.rate_hz > 250) r.Fail("rate_hz", "expected at most the control rate, 250 Hz");
  p.range_noise = r.NonNegative("range_noise", p.range_noise);
  p.dropout = r.NonNegative("dropout", p.dropout);
  if (p.dropout >= 1) r.Fail("dropout", "expected a probability in [0, 1)");
  if (r.Has("map_resolution")) p.map_resolution = r.PositiveNumber("map_resolution");
  if (p.map_resolution < 0.02 || p.map_resolution > 1.0)
    r.Fail("map_resolution", "expected 0.02 to 1 m");
  if (r.Has("carve_range")) p.carve_range = r.PositiveNumber("carve_range");
  p.eager_octree = r.Bool("eager_octree", p.eager_octree);
  return p;
}

}  // namespace skystop
