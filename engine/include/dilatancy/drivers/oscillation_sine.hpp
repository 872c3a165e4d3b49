#pragma once
// Oscillatory shear through the walls: x_G^± = ±A sin(Ω t) (paper, section 2), so that the
// effective strain is γ0,eff = 2A/L0 (eq. (1)).
#include <cmath>

#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct OscillationSine {
  // Sets the walls' sideways position and velocity at time t.
  static inline void advance(Walls& w, const DriveParams& d, double t) {
    const double phase = d.omega * (t - d.time_origin);
    const double x = d.amplitude * std::sin(phase);
    const double v = d.amplitude * d.omega * std::cos(phase);
    w.x_shift_top = x;
    w.x_shift_bottom = -x;
    w.vx_top = v;
    w.vx_bottom = -v;
  }
};

}  // namespace dilatancy
