#include "engine/guidance.h"

#include <cmath>

namespace skystop {

double GuidanceSectorYaw(int k) { return 2.0 * M_PI * k / kGuidanceSectors; }

std::vector<int8_t> HandBackSectors(const safety::Supervisor& supervisor, const safety::MapQuery& map,
                                    double speed) {
  std::vector<int8_t> accepted;
  if (supervisor.state() != safety::SupervisorState::kHolding) return accepted;
  accepted.reserve(kGuidanceSectors);
  for (int k = 0; k < kGuidanceSectors; ++k) {
    const double a = GuidanceSectorYaw(k);
    const Eigen::Vector3d v(speed * std::cos(a), speed * std::sin(a), 0.0);
    accepted.push_back(supervisor.JudgeHandBack(v, map).accept ? 1 : 0);
  }
  return accepted;
}

}  // namespace skystop
