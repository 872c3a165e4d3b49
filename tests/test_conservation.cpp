// Conservation in a fully periodic box (no walls): momentum to round-off with friction and
// damping; energy without dissipation (ξ = 0, μ = 0) shows no systematic drift.
#include <gtest/gtest.h>

#include <cmath>

#include <dilatancy/contacts.hpp>
#include <dilatancy/neighbor_list.hpp>
#include <dilatancy/placement.hpp>
#include <dilatancy/protocol.hpp>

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

// The optimised pair loop (vectorised, AVX-512 where the CPU has it, sums grouped per half
// row) against a plain reference: contact_forces (contacts.cpp) evaluates each contact in a
// scalar loop of its own (its own minimum image, divisions, the law's branches), and the
// per-disk sums here add its forces one by one. On a sheared packing between walls, sorted in
// cell order as the protocol runs it, with and without friction: every disk's force and torque
// after one step must agree to round-off.
TEST(PairLoops, FastLoopMatchesAPlainReferenceLoop) {
  for (double mu : {1.0, 0.0}) {
    ProtocolParams pp;
    pp.n = 400;
    pp.mu = mu;
    pp.gamma = 0.1;
    pp.frequency = 1e-2;
    pp.transient_cycles = 0;
    pp.measured_cycles = 1;
    pp.samples_per_cycle = 4;
    pp.growth_steps = 2000;
    const ProtocolResult r = run_protocol(pp);
    State s = r.final_state;
    build_pairs(s);  // a fresh list, so the step below does not rebuild (and renumber)
    ASSERT_GT(s.pairs.size(), 800u) << "enough pairs for the vectorised blocks";
    const std::vector<ContactForce> contacts = contact_forces(s, r.shear_effects, r.final_settings);
    const auto& p = s.particles;
    std::vector<double> fx(s.n_total(), 0.0), fy(s.n_total(), 0.0), ft(s.n_total(), 0.0);
    double scale = 0;
    for (const ContactForce& c : contacts) {
      double dx = p.x[c.i] - p.x[c.j];
      dx -= s.box.lx * std::nearbyint(dx / s.box.lx);
      const double dy = p.y[c.i] - p.y[c.j];
      const double r_ij = std::hypot(dx, dy), nx = dx / r_ij, ny = dy / r_ij;
      const double gx = c.normal * nx - c.tangential * ny, gy = c.normal * ny + c.tangential * nx;
      fx[c.i] += gx;
      fy[c.i] += gy;
      fx[c.j] -= gx;
      fy[c.j] -= gy;
      ft[c.i] += c.tangential;
      ft[c.j] += c.tangential;
      scale = std::max(scale, std::fabs(c.normal));
    }
    ASSERT_GT(contacts.size(), 300u);
    StepSums sums;
    advance(s, r.shear_effects, r.final_settings, 1, sums);
    ASSERT_EQ(s.pairs.builds, r.final_state.pairs.builds + 1) << "the step must not rebuild";
    double worst_force = 0, worst_torque = 0;
    for (std::size_t i = 0; i < s.n_total(); ++i) {
      const ForceRow& f = s.particles.force[i];
      worst_force = std::max({worst_force, std::fabs(f.fx() - fx[i]), std::fabs(f.fy() - fy[i])});
      worst_torque =
          std::max(worst_torque, std::fabs(f.torque(p.radius[i]) - (-p.radius[i] * ft[i])));
    }
    std::printf("mu %g: %zu contacts, %zu pairs, largest |f_n| %.3e, worst difference: force "
                "%.2e, torque %.2e\n",
                mu, contacts.size(), s.pairs.size(), scale, worst_force, worst_torque);
    EXPECT_LT(worst_force, 1e-12 * scale) << "mu = " << mu;
    EXPECT_LT(worst_torque, 1e-12 * scale) << "mu = " << mu;
  }
}

}  // namespace
}  // namespace dilatancy
