#pragma once
// "none" for the wall-height slot: walls keep their heights (or there are no walls).
#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct PressureNone {
  static inline void advance(Walls&, const Box&, const DriveParams&, double) {}
};

}  // namespace dilatancy
