// Conservation in a fully periodic box (no walls): momentum to round-off with friction and
// damping; energy without dissipation (ξ = 0, μ = 0) shows no systematic drift.
#include <gtest/gtest.h>

#include <cmath>

#include <dilatancy/placement.hpp>

#include "scenes.hpp"

namespace dilatancy {
namespace {

// A dense packing relaxed with damping, then given random velocities.
SceneSetup agitated_packing(double mu, double xi, double speed) {
  Scene sc = testing::periodic_packing(200, 0.86, 0.0, mu, 7);
  SceneSetup s = prepare_scene(sc);
  StepSums sums;
  advance(s.state, s.effects, s.settings, 4000, sums);  // shed the placement overlaps
  s.settings.contact.xi_n = s.settings.contact.xi_t = xi;
  Random rng(11);
  auto& p = s.state.particles;
  for (std::size_t i = 0; i < s.state.n_bulk; ++i) {
    p.vx[i] = p.ux[i] = speed * (2 * rng.uniform() - 1);
    p.vy[i] = p.uy[i] = speed * (2 * rng.uniform() - 1);
  }
  return s;
}

TEST(Conservation, MomentumOfAPeriodicBoxIsConservedToRoundOff) {
  SceneSetup s = agitated_packing(0.5, 1.0, 1e-2);
  ASSERT_EQ(s.effects.tangential, TangentialLaw::cundall_strack);
  const double px0 = bulk_momentum_x(s.state), py0 = bulk_momentum_y(s.state);
  double scale = 0;  // Σ m |v|: what round-off is relative to
  for (std::size_t i = 0; i < s.state.n_bulk; ++i)
    scale += std::hypot(s.state.particles.vx[i], s.state.particles.vy[i]) / s.state.particles.inv_mass[i];
  StepSums sums;
  advance(s.state, s.effects, s.settings, 10000, sums);
  EXPECT_NEAR(bulk_momentum_x(s.state), px0, 1e-12 * scale);
  EXPECT_NEAR(bulk_momentum_y(s.state), py0, 1e-12 * scale);
}

TEST(Conservation, EnergyWithoutDissipationShowsNoDrift) {
  // Contacts open and close at this agitation. The measured energy fluctuates by O((ω0 Δt)²)
  // about the conserved shadow energy of symplectic Euler — ±0.3 % at Δt = 0.05, enough to
  // move a 1000-step mean by 1e-3 — so the step is 0.02 here, where a systematic drift would
  // still show and the fluctuation does not.
  SceneSetup s = agitated_packing(0.0, 0.0, 1e-2);
  s.settings.dt = 0.02;
  ASSERT_EQ(s.effects.tangential, TangentialLaw::none);
  const int steps = 100000, window = 1000;
  double first = 0, last = 0;
  for (int k = 0; k < steps; ++k) {
    const ContactObservation obs = testing::step_once(s);
    const double e = kinetic_energy(s.state) + obs.elastic_energy;
    if (k < window) first += e;
    if (k >= steps - window) last += e;
  }
  first /= window;
  last /= window;
  std::printf("mean energy, first 1000 steps %.9e, last 1000 %.9e, relative change %.2e\n", first,
              last, (last - first) / first);
  EXPECT_LT(std::fabs(last - first) / first, 1e-3);
}

}  // namespace
}  // namespace dilatancy

namespace dilatancy {
namespace {

// The stepper has two pair loops: the vectorised one for ordinary steps and a scalar one that
// also observes (the last step of a chunk). They must agree.
TEST(PairLoops, ObservedAndFastLoopsGiveTheSameStep) {
  for (double mu : {0.0, 0.5}) {
    SceneSetup a = agitated_packing(mu, 1.0, 1e-2);
    SceneSetup b = a;
    StepSums sums;
    for (int k = 0; k < 50; ++k) {
      advance(a.state, a.effects, a.settings, 1, sums);  // fast loop
      ContactObservation obs;
      advance(b.state, b.effects, b.settings, 1, sums, &obs);  // observed loop
    }
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < a.state.n_bulk; ++i) {
      worst = std::max(worst, std::fabs(a.state.particles.vx[i] - b.state.particles.vx[i]));
      worst = std::max(worst, std::fabs(a.state.particles.spin[i] - b.state.particles.spin[i]));
      scale = std::max(scale, std::fabs(a.state.particles.vx[i]));
    }
    EXPECT_LT(worst, 1e-12 * scale) << "mu = " << mu;
  }
}

}  // namespace
}  // namespace dilatancy
