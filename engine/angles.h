#pragma once
// Angles: the one wrap (radians into [-pi, pi], nearest representative).

#include <cmath>

namespace skystop {

inline double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace skystop
