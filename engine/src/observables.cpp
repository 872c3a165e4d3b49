#include "dilatancy/observables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "dilatancy/errors.hpp"

namespace dilatancy {

double area_fraction(const State& s) {
  const auto& p = s.particles;
  double area = 0;  // Σ π d²/4 = Σ π r²
  for (std::size_t i = 0; i < s.n_bulk; ++i) area += std::numbers::pi * p.radius[i] * p.radius[i];
  if (!s.walls.present) return area / (s.box.lx * s.box.ly);
  // Half of each wall disk lies between the two rows: N_w π d0²/4 in all (eq. (10)).
  const double d0 = s.walls.diameter;
  area += s.walls.disks_per_wall * std::numbers::pi * d0 * d0 / 4.0;
  return area / (s.box.lx * (s.walls.y_top - s.walls.y_bottom));
}

double kinetic_energy(const State& s) {
  const auto& p = s.particles;
  double e = 0;
  for (std::size_t i = 0; i < s.n_bulk; ++i) {
    // u: the velocity at the time of the positions, so kinetic and elastic energy match.
    e += 0.5 * (p.ux[i] * p.ux[i] + p.uy[i] * p.uy[i]) / p.inv_mass[i];
    e += 0.5 * p.spin[i] * p.spin[i] / p.inv_inertia[i];
  }
  return e;
}

double translational_kinetic_energy(const State& s) {
  const auto& p = s.particles;
  double e = 0;
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    e += 0.5 * (p.ux[i] * p.ux[i] + p.uy[i] * p.uy[i]) / p.inv_mass[i];
  return e;
}

double bulk_momentum_x(const State& s) {
  double m = 0;
  for (std::size_t i = 0; i < s.n_bulk; ++i) m += s.particles.vx[i] / s.particles.inv_mass[i];
  return m;
}

double bulk_momentum_y(const State& s) {
  double m = 0;
  for (std::size_t i = 0; i < s.n_bulk; ++i) m += s.particles.vy[i] / s.particles.inv_mass[i];
  return m;
}

void check_finite(const State& s) {
  const auto& p = s.particles;
  for (std::size_t i = 0; i < s.n_bulk; ++i) {
    const double sum = p.x[i] + p.y[i] + p.vx[i] + p.vy[i] + p.spin[i] + p.force[i].fx() + p.force[i].fy();
    if (!std::isfinite(sum))
      throw UnstableRun("non-finite position, velocity or force of disk " + std::to_string(i),
                        s.step);
  }
  if (!s.walls.present) return;
  if (!std::isfinite(s.walls.y_top + s.walls.y_bottom + s.walls.v_top + s.walls.v_bottom))
    throw UnstableRun("non-finite wall position or velocity", s.step);
  // A disk whose centre is beyond a wall row's centres has gone through that wall.
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    if (p.y[i] <= s.walls.y_bottom || p.y[i] >= s.walls.y_top)
      throw UnstableRun("disk " + std::to_string(i) + " left the space between the walls (y = " +
                            std::to_string(p.y[i]) + ")",
                        s.step);
}

void check_kinetic_energy(const State& s, double dt) {
  const auto& p = s.particles;
  // Compared as speeds (translational and the rim's), so one bound serves every mass.
  const double v_max = 0.5 * s.pairs.skin / dt;
  const double v2_max = v_max * v_max;
  auto report = [&](const std::string& who, double mass, double v2) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "energy blow-up: kinetic energy %.6g of %s exceeds the bound %.6g = m (skin/2dt)^2 / 2 "
                  "(it moves %.3g per step, more than half the skin %.3g)",
                  0.5 * mass * v2, who.c_str(), 0.5 * mass * v2_max, std::sqrt(v2) * dt, s.pairs.skin);
    throw UnstableRun(b, s.step);
  };
  for (std::size_t i = 0; i < s.n_bulk; ++i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i];
    const double rim = p.spin[i] * p.radius[i];
    if (v2 > v2_max || rim * rim > v2_max)
      report("disk " + std::to_string(i), 1 / p.inv_mass[i], std::max(v2, rim * rim));
  }
  if (!s.walls.present) return;
  const double vt2 = s.walls.v_top * s.walls.v_top + s.walls.vx_top * s.walls.vx_top;
  const double vb2 = s.walls.v_bottom * s.walls.v_bottom + s.walls.vx_bottom * s.walls.vx_bottom;
  if (vt2 > v2_max) report("the top wall", s.walls.mass, vt2);
  if (vb2 > v2_max) report("the bottom wall", s.walls.mass, vb2);
}

}  // namespace dilatancy
