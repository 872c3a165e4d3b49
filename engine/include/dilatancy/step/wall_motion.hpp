#pragma once
// The walls' step: read what the bulk did to them, move them (the pressure and oscillation
// slots, drivers/), put their disks where they now are.
#include <algorithm>
#include <cstddef>

#include "dilatancy/observables.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"
#include "dilatancy/step/hot_rows.hpp"
#include "dilatancy/step/pair_geometry.hpp"

namespace dilatancy {

template <class Pressure, class Oscillation>
struct WallMotion {
  // Adds this step's wall readings to `sums`, zeroes the wall disks' force rows unless
  // keep_forces, and returns the largest squared displacement of a wall disk since the last
  // build.
  [[gnu::noinline]] static double step(State& s, const StepSettings& set, StepSums& sums,
                                       bool keep_forces) {
    auto& p = s.particles;
    Walls& wl = s.walls;
    const std::size_t nb = s.n_bulk, nw = static_cast<std::size_t>(wl.disks_per_wall);
    double fxb = 0, fyb = 0, fxt = 0, fyt = 0;
    for (std::size_t k = 0; k < nw; ++k) {
      fxb += p.force[nb + k].fx();
      fyb += p.force[nb + k].fy();
      fxt += p.force[nb + nw + k].fx();
      fyt += p.force[nb + nw + k].fy();
    }
    if (!keep_forces)
      for (std::size_t k = nb; k < s.n_total(); ++k) p.force[k] = ForceRow{};
    wl.fx_bottom = fxb;
    wl.fy_bottom = fyb;
    wl.fx_top = fxt;
    wl.fy_top = fyt;
    const double l0 = s.box.lx;
    ++sums.steps;
    sums.pressure_top += fyt / l0;
    sums.pressure_bottom += -fyb / l0;
    sums.shear_stress += (fxb - fxt) / (2.0 * l0);

    Pressure::advance(wl, s.box, set.drive, set.dt);
    Oscillation::advance(wl, set.drive, s.time + set.dt);
    place_wall_disks(s);
    refresh_hot(s, nb, s.n_total());
    double moved2 = 0;
    const double lx = s.box.lx, half_lx = 0.5 * lx;
    for (std::size_t k = nb; k < s.n_total(); ++k) {
      // Wall disks are wrapped as they are placed: their displacement is a minimum image.
      const double dx = minimum_image(p.x[k] - p.x_at_build[k], lx, half_lx);
      const double dy = p.y[k] - p.y_at_build[k];
      moved2 = std::max(moved2, dx * dx + dy * dy);
    }
    return moved2;
  }
};

}  // namespace dilatancy
