#pragma once
// The bulk's symplectic Euler step, as in the paper: v ← v + Δt F(x(t), ·)/m, then
// x(t+Δt) = x(t) + Δt v, with the velocity the dashpots see, u(t+Δt) = v + (Δt/2) a
// (stepper.hpp says why), and the spin ω ← ω + Δt T/I with the torque of eq. (6).
#include <algorithm>
#include <cstddef>

#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"
#include "dilatancy/step/cpu_dispatch.hpp"

namespace dilatancy {

template <class Contact, class BodyForce>
struct BulkIntegrator {
  // A flat loop with no aliasing, so it vectorises. Positions, u and spin are read from and
  // written to the hot rows alone (hot_rows.hpp). Each force row is zeroed as it is read,
  // unless KeepForces (a run's last step: its forces are left for the caller). Returns the
  // largest squared displacement of a bulk disk since the last build (the rebuild test).
  // Disks [from, to) of the bulk: a team's members each take a range.
  template <bool KeepForces>
  DILATANCY_HOT_CLONES static double step(State& s, const StepSettings& set, std::size_t from,
                                          std::size_t to) {
    auto& p = s.particles;
    const double dt = set.dt, half = set.extrapolate_velocity ? 0.5 * dt : 0.0;  // u = v without it
    const double ax = BodyForce::ax(set.drive), ay = BodyForce::ay(set.drive);
    double* __restrict vx = p.vx.data();
    double* __restrict vy = p.vy.data();
    ForceRow* __restrict force = p.force.data();
    const double* __restrict inv_m = p.inv_mass.data();
    const double* __restrict inv_i = p.inv_inertia.data();
    HotRow* __restrict hot = p.hot.data();
    double moved2 = 0;
#pragma omp simd reduction(max : moved2)
    for (std::size_t i = from; i < to; ++i) {
      const double accel_x = force[i].fx() * inv_m[i] + ax, accel_y = force[i].fy() * inv_m[i] + ay;
      const double vxi = vx[i] + dt * accel_x, vyi = vy[i] + dt * accel_y;
      const double xi = hot[i].x + dt * vxi, yi = hot[i].y + dt * vyi;
      const double uxi = vxi + half * accel_x, uyi = vyi + half * accel_y;  // u(t+Δt)
      vx[i] = vxi;
      vy[i] = vyi;
      hot[i].x = xi;
      hot[i].y = yi;
      hot[i].ux = uxi;
      hot[i].uy = uyi;
      if constexpr (Contact::spin)
        hot[i].spin += dt * Contact::torque(hot[i].radius, force[i].ft_sum()) * inv_i[i];
      if constexpr (!KeepForces) force[i] = ForceRow{};
      const double dx = xi - hot[i].x_at_build, dy = yi - hot[i].y_at_build;  // bulk x is not wrapped between builds
      moved2 = std::max(moved2, dx * dx + dy * dy);
    }
    return moved2;
  }
};

}  // namespace dilatancy
