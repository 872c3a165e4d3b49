#pragma once
// "none" for the body-force slot: the paper's scenes have no gravity.
#include "dilatancy/drivers/drive_params.hpp"

namespace dilatancy {

struct BodyForceNone {
  static inline double ax(const DriveParams&) { return 0.0; }
  static inline double ay(const DriveParams&) { return 0.0; }
};

}  // namespace dilatancy
