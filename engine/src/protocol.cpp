// The paper's protocol (section 2): the state it starts from (placement) and the pressure it
// applies; the run itself, growth, relaxation and shear, is protocol_run.cpp.
#include "dilatancy/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dilatancy/placement.hpp"
#include "dilatancy/protocol_geometry.hpp"

namespace dilatancy {

double applied_pressure(const ProtocolParams& prm, double step) {
  if (prm.pressure_ramp_steps <= 0) return prm.pressure;
  return prm.pressure * std::clamp(step / static_cast<double>(prm.pressure_ramp_steps), 0.0, 1.0);
}

State make_protocol_state(const ProtocolParams& prm) {
  validate(prm);
  State s;
  const std::size_t n = static_cast<std::size_t>(prm.n);
  s.n_bulk = n;
  double area = 0;
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = kProtocolDiameters[(4 * i) / n];  // N/4 disks of each size
    area += std::numbers::pi * d[i] * d[i] / 4.0;
  }
  const double d0 = 1.0;
  const int n_wall = protocol_wall_disks(prm.n, prm.phi_ini);
  const double l0 = n_wall * d0;
  const double ly = protocol_box_height(area, n_wall, prm.phi_ini, prm.phi_ini_region);

  s.box.lx = l0;
  s.box.ly = ly;
  s.box.periodic_y = false;
  Walls& w = s.walls;
  w.present = true;
  w.disks_per_wall = n_wall;
  w.diameter = d0;
  w.mass = n_wall * 1.0;  // m_w = N_w m0
  w.damping = prm.wall_damping;  // ξ_d of eq. (2); the paper's ξ_d = ξ_n = 1
  w.y_bottom = -ly / 2;
  w.y_top = ly / 2;
  w.base_x.resize(n_wall);
  for (int k = 0; k < n_wall; ++k) w.base_x[k] = (k + 0.5) * d0;

  auto& p = s.particles;
  p.resize(n + 2 * static_cast<std::size_t>(n_wall));
  for (std::size_t i = 0; i < n; ++i) {
    const double m = d[i] * d[i];  // mass ∝ d², m0 = 1
    p.inv_mass[i] = 1.0 / m;
    p.inv_inertia[i] = 8.0 / (m * d[i] * d[i]);  // I = m d²/8
  }
  for (std::size_t k = n; k < p.size(); ++k) p.radius[k] = d0 / 2;

  std::vector<double> start_r(n);
  for (std::size_t i = 0; i < n; ++i) start_r[i] = 0.5 * placement_diameter(d[i], 0.0);
  Random rng(static_cast<std::uint64_t>(prm.seed));
  std::vector<double> x, y;
  place_random(start_r, l0, w.y_bottom + d0 / 2, w.y_top - d0 / 2, rng, x, y);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = x[i];
    p.y[i] = y[i];
    p.radius[i] = start_r[i];
  }
  s.pairs.skin = prm.skin;
  place_wall_disks(s);
  return s;
}

ProtocolResult run_protocol(const ProtocolParams& prm, const ProgressFn& progress) {
  RunControl control;
  control.progress = progress;
  return run_protocol(prm, control);
}

}  // namespace dilatancy
