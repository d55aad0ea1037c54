#include "engine/guidance.h"

#include <cmath>

namespace skystop {

double GuidanceSectorYaw(int k) { return 2.0 * M_PI * k / kGuidanceSectors; }

int8_t HandBackSector(const safety::Supervisor& supervisor, const safety::MapQuery& map, double speed, int k) {
  const double a = GuidanceSectorYaw(k);
  const Eigen::Vector3d v(speed * std::cos(a), speed * std::sin(a), 0.0);
  return supervisor.JudgeHandBack(v, map).accept ? 1 : 0;
}

std::vector<int8_t> HandBackSectors(const safety::Supervisor& supervisor, const safety::MapQuery& map,
                                    double speed) {
  std::vector<int8_t> accepted;
  if (supervisor.state() != safety::SupervisorState::kHolding) return accepted;
  accepted.reserve(kGuidanceSectors);
  for (int k = 0; k < kGuidanceSectors; ++k) accepted.push_back(HandBackSector(supervisor, map, speed, k));
  return accepted;
}

}  // namespace skystop
