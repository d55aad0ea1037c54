#pragma once
// Faults injected into a trial (interfaces.md section 6, `--fault NAME=VALUE`): what the
// hardware and the world do wrong, so that the safety method's degradation can be measured
// as a curve (`experiment --fault-sweep`). Every fault is off at its default, and a trial
// with no fault is the same trial, byte for byte, as before faults existed. Declared with
// their units and ranges in the parameter table (section "fault").
//
// What each one does (engine/trial.cpp, engine/physics.cpp):
// - sensor.dropout, sensor.noise: added to the sensor's own dropout probability (combined
//   as independent losses) and range noise (added in quadrature).
// - map.latency: each scan reaches the observed map this long after it was taken.
// - state.noise, state.bias: the state estimate the safety module sees (position and
//   velocity) carries white noise of this standard deviation, and a constant position bias
//   of this size in a horizontal direction drawn from the seed. The controller flies the
//   true state (an estimator's error seen by the monitor alone).
// - rotor.efficiency, rotor.fail_at: rotor 0 (front left) gives this fraction of its
//   thrust; from fail_at seconds on, none.
// - wind.speed, wind.gust: a steady horizontal wind from a direction drawn from the seed,
//   plus gusts (each horizontal axis an Ornstein-Uhlenbeck process, 2 s correlation time,
//   this standard deviation); the drag acts on the velocity relative to the air.
// - gamepad.unplug_at: from this time on the pilot's sticks are neutral (a pad pulled out).

#include <cstdint>
#include <limits>

namespace skystop {

struct Faults {
  double sensor_dropout = 0;  ///< probability, on top of sensor.dropout
  double sensor_noise = 0;    ///< m, range noise on top of sensor.range_noise
  double map_latency = 0;     ///< s
  double state_noise = 0;     ///< m and m/s
  double state_bias = 0;      ///< m
  double rotor_efficiency = 1;  ///< thrust factor of rotor 0
  double rotor_fail_at = std::numeric_limits<double>::infinity();  ///< s
  double wind_speed = 0;      ///< m/s
  double wind_gust = 0;       ///< m/s
  double gamepad_unplug_at = std::numeric_limits<double>::infinity();  ///< s

  bool Any() const {
    return sensor_dropout > 0 || sensor_noise > 0 || map_latency > 0 || state_noise > 0 || state_bias > 0 ||
           rotor_efficiency != 1 || rotor_fail_at != std::numeric_limits<double>::infinity() ||
           wind_speed > 0 || wind_gust > 0 || gamepad_unplug_at != std::numeric_limits<double>::infinity();
  }
};

}  // namespace skystop
