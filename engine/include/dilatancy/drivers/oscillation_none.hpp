#pragma once
// "none" for the shear slot: the walls do not move sideways.
#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct OscillationNone {
  static inline void advance(Walls&, const DriveParams&, double) {}
};

}  // namespace dilatancy
