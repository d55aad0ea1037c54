#pragma once
// Small worlds built by hand for the renderer tests (no world files involved).
#include "engine/world.h"

namespace skystop::render::test {

/// Open ground, one box straight ahead of the start (at x = 4), a few trunks off to the side.
World SmallWorld();
/// A forest-like arena: `trunks` trunks on a jittered grid in x in [2, 42], y in [-10, 10].
World ForestWorld(int trunks = 120);

}  // namespace skystop::render::test
