#pragma once
// The trainee guidance's verdicts while held: which full-stick pushes the hand-back rule
// would accept, one per direction sector. The game's arrows and banners (app/trial_frame.h)
// and the `trained` pilot (engine/pilots.cpp) ask this one function.

#include "safety/map_query.h"
#include "safety/supervisor.h"

#include <cstdint>
#include <vector>

namespace skystop {

/// Directions the guidance judges while held (every 22.5 degrees).
constexpr int kGuidanceSectors = 16;

/// World yaw (rad) of sector k of kGuidanceSectors: 2 pi k / n.
double GuidanceSectorYaw(int k);

/// The hand-back rule's verdict on a horizontal push at `speed` (m/s) in sector k's
/// direction: 1 accepted, 0 refused. Changes nothing.
int8_t HandBackSector(const safety::Supervisor& supervisor, const safety::MapQuery& map, double speed, int k);

/// The hand-back rule's verdict on a horizontal push at `speed` (m/s; the guidance uses full
/// stick forward) in each sector's direction: 1 accepted, 0 refused. Empty when the
/// supervisor is not holding. Changes nothing (Supervisor::JudgeHandBack).
std::vector<int8_t> HandBackSectors(const safety::Supervisor& supervisor, const safety::MapQuery& map,
                                    double speed);

}  // namespace skystop
