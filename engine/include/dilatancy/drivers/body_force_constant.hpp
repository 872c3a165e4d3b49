#pragma once
// A constant body acceleration g on every bulk disk (F = m g): gravity, for scenes that ask.
#include "dilatancy/drivers/drive_params.hpp"

namespace dilatancy {

struct BodyForceConstant {
  static inline double ax(const DriveParams& d) { return d.gravity_x; }
  static inline double ay(const DriveParams& d) { return d.gravity_y; }
};

}  // namespace dilatancy
