#include "scenes.hpp"

#include <cmath>
#include <numbers>

#include <dilatancy/placement.hpp>

namespace dilatancy::testing {

Scene head_on_pair(double diameter, double dt, double gap, double speed) {
  Scene sc;
  sc.lx = sc.ly = 20;
  sc.dt = dt;
  sc.contact.mu = 0;
  DiskSpec a, b;
  a.diameter = b.diameter = diameter;
  a.x = 10 - diameter / 2 - gap / 2;
  b.x = 10 + diameter / 2 + gap / 2;
  a.y = b.y = 10;
  a.vx = speed;
  b.vx = -speed;
  sc.particles = {a, b};
  return sc;
}

Scene disk_on_floor(double mu, double gravity, double dt) {
  Scene sc;
  const double big = 1e5;  // curvature drop over a unit of travel: 1e-5, far below δ
  sc.lx = big;
  sc.dt = dt;
  sc.contact.mu = mu;
  WallsSpec w;
  w.diameter = big;
  w.y_bottom = -big / 2;       // floor surface at y = 0
  w.y_top = 10 + big / 2;      // ceiling surface at y = 10, never touched
  sc.walls = w;
  sc.gravity_y = -gravity;
  DiskSpec d;
  d.diameter = 1;
  d.x = big / 2;
  d.y = 0.5 - gravity;  // resting overlap m g / kn = g for a unit disk
  sc.particles = {d};
  return sc;
}

Scene periodic_packing(int n, double phi, double speed, double mu, std::uint64_t seed) {
  static constexpr double sizes[4] = {1.0, 0.9, 0.8, 0.7};
  Scene sc;
  double area = 0;
  std::vector<double> d(n);
  for (int i = 0; i < n; ++i) {
    d[i] = sizes[(4 * i) / n];
    area += std::numbers::pi * d[i] * d[i] / 4;
  }
  sc.lx = sc.ly = std::sqrt(area / phi);
  sc.contact.mu = mu;
  // Placed smaller, then scaled up: overlaps of a few percent at phi above jamming.
  std::vector<double> r(n);
  const double shrink = std::min(1.0, std::sqrt(0.45 / phi));  // RSA jams near 0.55
  for (int i = 0; i < n; ++i) r[i] = 0.5 * d[i] * shrink;
  Random rng(seed);
  std::vector<double> x, y;
  place_random(r, sc.lx, 0, sc.ly, rng, x, y);
  for (int i = 0; i < n; ++i) {
    DiskSpec s;
    s.x = x[i];
    s.y = y[i];
    s.diameter = d[i];
    s.vx = speed * (2 * rng.uniform() - 1);
    s.vy = speed * (2 * rng.uniform() - 1);
    sc.particles.push_back(s);
  }
  return sc;
}

ProtocolParams one_fast_cycle(int n, double mu, double gamma) {
  ProtocolParams p;
  p.n = n;
  p.mu = mu;
  p.pressure = 2e-3;
  p.gamma = gamma;
  p.frequency = 0.01;
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  p.growth_steps = 2000;
  p.samples_per_cycle = 10;
  return p;
}

ProtocolParams sheared_walled_params(double mu, int slip_rule) {
  ProtocolParams pp;
  pp.n = 400;
  pp.mu = mu;
  pp.slip_rule = slip_rule;
  pp.gamma = 0.1;
  pp.frequency = 1e-2;
  pp.transient_cycles = 0;
  pp.measured_cycles = 1;
  pp.samples_per_cycle = 4;
  pp.growth_steps = 2000;
  return pp;
}

ContactObservation step_once(SceneSetup& s) {
  StepSums sums;
  ContactObservation obs;
  advance(s.state, s.effects, s.settings, 1, sums, &obs);
  return obs;
}

}  // namespace dilatancy::testing
