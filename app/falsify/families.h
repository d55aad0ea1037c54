#pragma once
// `skystop falsify`'s case generators: seeded parametric families of small worlds and pilots
// aimed at each other. A family maps a parameter vector u in the unit cube [0, 1]^d to a
// case (a world file and a pilot file as YAML text, a trial seed and a time limit), so that
// random sampling draws u uniformly and the search perturbs u. Everything here is a pure
// function of its arguments: the same u and seed give the same text, byte for byte.

#include "safety/random.h"

#include <cstdint>
#include <string>
#include <vector>

namespace skystop::app::falsify {

/// The families, in their canonical order (the order of the campaign and of its report).
const std::vector<std::string>& FamilyNames();
bool IsFamily(const std::string& name);

/// What the generators need to know about the vehicle (from the loaded asset files).
struct VehicleShape {
  double radius = 0.155;  ///< half the rotor span: the hull's horizontal reach (m)
  double up = 0.04;       ///< hull top above the centre (m)
  double down = 0.025;    ///< hull bottom below the centre (m)
};

/// One generated case.
struct CaseSpec {
  std::string family;
  std::vector<double> u;   ///< the parameter vector that produced it
  uint64_t seed = 0;       ///< the trial's --seed
  double max_time = 0;     ///< s; a multiple of 0.5 (exact in text)
  std::string world_yaml;  ///< a world file (interfaces.md section 2)
  std::string pilot_yaml;  ///< a pilot file (section 3)
  std::string params;      ///< the decoded parameters, "key=value ..." (no commas)
};

/// The longest time limit a case gets (s): a 5 mm/s creep aimed half a metre out.
constexpr double kMaxCaseTime = 120.0;
/// Every family but `arena` ends its parameter vector with these: the case's offset on the
/// map's grid along x, y and z (each in [0, resolution); z is 0 where the flight is aimed at
/// the ground or the operator model flies), and the vehicle's heading turned -45..45 degrees
/// from the flight's, the sticks turned back so that the flight is the same.
constexpr int kPlacementDims = 4;

/// Length of a family's parameter vector.
int Dimensions(const std::string& family);
/// A uniform draw from the unit cube of `family`.
std::vector<double> SampleUnit(const std::string& family, Rng* rng);
/// A Gaussian step of size sigma (per coordinate) from u, reflected back into [0, 1].
std::vector<double> Perturb(const std::vector<double>& u, double sigma, Rng* rng);
/// Builds the case of `family` at u; `name` becomes the world's name. `builtin_worlds` maps
/// the arena family's worlds: the text of worlds/forest.yaml and worlds/warehouse.yaml.
/// `map_resolution` is the observed map's cell edge (sensor.map_resolution, m).
CaseSpec BuildCase(const std::string& family, const std::vector<double>& u, uint64_t seed,
                   const std::string& name, const VehicleShape& vehicle,
                   const std::vector<std::string>& builtin_worlds, double map_resolution);

}  // namespace skystop::app::falsify
