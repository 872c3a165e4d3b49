#pragma once
// Constant-pressure walls, eq. (2) of Ishima & Hayakawa (2021):
//   m_w dv^±/dt = ±(P_w^± − P) L0 − ξ_d v^±,
// with P_w^± the force the bulk exerts on that wall (outward positive) divided by L0.
// Integrated with the same symplectic Euler step as the disks.
#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct PressureControl {
  static inline void advance(Walls& w, const Box& box, const DriveParams& d, double dt) {
    const double l0 = box.lx;
    const double p_top = w.fy_top / l0;         // bulk pushes the top wall up (+y)
    const double p_bottom = -w.fy_bottom / l0;  // and the bottom wall down (−y)
    w.v_top += dt * ((p_top - d.pressure) * l0 - w.damping * w.v_top) / w.mass;
    w.v_bottom += dt * (-(p_bottom - d.pressure) * l0 - w.damping * w.v_bottom) / w.mass;
    w.y_top += dt * w.v_top;
    w.y_bottom += dt * w.v_bottom;
  }
};

}  // namespace dilatancy
