// Conservation in a fully periodic box (no walls): momentum to round-off with friction and
// damping; energy without dissipation (ξ = 0, μ = 0) shows no systematic drift.
#include <gtest/gtest.h>

#include <string>

#include <cmath>

#include <dilatancy/contacts.hpp>
#include <dilatancy/neighbor_list.hpp>
#include <dilatancy/placement.hpp>
#include <dilatancy/protocol.hpp>
#include <dilatancy/stepper.hpp>
#if DILATANCY_HAVE_AVX512_LOOP
#include <dilatancy/transpose_avx512.hpp>
#endif

#include "scenes.hpp"

namespace dilatancy {
namespace {

using Frictional = Contact<NormalLinearDashpot, TangentialCundallStrack>;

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

// The optimised pair loops (the AVX-512 one where the CPU has it, and the portable one; sums
// grouped per half row) against a plain reference: contact_forces (contacts.cpp) evaluates each contact in a
// scalar loop of its own (its own minimum image, divisions, the law's branches), and the
// per-disk sums here add its forces one by one. On a sheared packing between walls, sorted in
// cell order as the protocol runs it, with and without friction: every disk's force and torque
// after one step must agree to round-off.
// A sheared packing between walls, as the protocol leaves it (sorted in cell order), with a
// fresh pair list so that the step below does not rebuild (and renumber).
ProtocolResult sheared_packing(double mu, int slip_rule) {
  return run_protocol(testing::sheared_walled_params(mu, slip_rule));
}

struct LoopCheck {
  std::string loop;
  std::size_t contacts = 0, pairs = 0;
  double scale = 0, worst_force = 0, worst_torque = 0;
};

// One step of `loop` from `state` against the plain reference: every disk's force and torque.
LoopCheck check_one_step(State s, const EffectSet& e, const StepSettings& set, PairLoop loop) {
  build_pairs(s);
  const long long builds = s.pairs.builds;
  const std::vector<ContactForce> contacts = contact_forces(s, e, set);
  const auto& p = s.particles;
  std::vector<double> fx(s.n_total(), 0.0), fy(s.n_total(), 0.0), ft(s.n_total(), 0.0);
  LoopCheck out;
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
    out.scale = std::max(out.scale, std::fabs(c.normal));
  }
  out.contacts = contacts.size();
  out.pairs = s.pairs.size();
  StepSums sums;
  set_pair_loop(loop);
  out.loop = pair_loop_in_use();
  advance(s, e, set, 1, sums);
  set_pair_loop(PairLoop::fastest);
  EXPECT_EQ(s.pairs.builds, builds) << "the step must not rebuild";
  for (std::size_t i = 0; i < s.n_total(); ++i) {
    const ForceRow& f = s.particles.force[i];
    out.worst_force = std::max({out.worst_force, std::fabs(f.fx() - fx[i]), std::fabs(f.fy() - fy[i])});
    out.worst_torque =
        std::max(out.worst_torque, std::fabs(Frictional::torque(p.radius[i], f.ft_sum()) - (-p.radius[i] * ft[i])));
  }
  std::printf("%s loop, %s: %zu contacts, %zu pairs, largest |f_n| %.3e, worst difference: force %.2e, torque %.2e\n",
              out.loop.c_str(), describe(e).c_str(), out.contacts, out.pairs, out.scale, out.worst_force,
              out.worst_torque);
  return out;
}

TEST(PairLoops, FastLoopMatchesAPlainReferenceLoop) {
  struct Case {
    double mu;
    int slip_rule;  // 1: eq. (9)'s capped force (TangentialCoulombCapped)
  };
  for (PairLoop loop : {PairLoop::fastest, PairLoop::avx2, PairLoop::portable})
  for (const auto [mu, slip_rule] : {Case{1.0, 0}, Case{0.0, 0}, Case{1.0, 1}}) {
    const ProtocolResult r = sheared_packing(mu, slip_rule);
    const LoopCheck k = check_one_step(r.final_state, r.shear_effects, r.final_settings, loop);
    ASSERT_GT(k.pairs, 800u) << "enough pairs for the vectorised blocks";
    ASSERT_GT(k.contacts, 300u);
    EXPECT_LT(k.worst_force, 1e-12 * k.scale) << k.loop << ", mu = " << mu << ", slip_rule " << slip_rule;
    EXPECT_LT(k.worst_torque, 1e-12 * k.scale) << k.loop << ", mu = " << mu << ", slip_rule " << slip_rule;
  }
}

// The same for the Hertz–Mindlin contact (issue 30), whose laws read R* and m*: the sheared
// packing above with its contacts switched to Hertz–Mindlin (E = 50, the overlaps of the
// linear spring's packing), every loop against the plain reference.
TEST(PairLoops, HertzMindlinLoopsMatchThePlainReference) {
  const ProtocolResult r = sheared_packing(1.0, 0);
  for (PairLoop loop : {PairLoop::fastest, PairLoop::avx2, PairLoop::portable})
  for (double mu : {1.0, 0.0}) {
    StepSettings set = r.final_settings;
    set.contact.normal_law = NormalLaw::hertz_material;
    set.contact.tangential_law = TangentialLaw::mindlin;
    set.contact.mu = mu;
    const EffectSet e = minimal_effects(set.contact, set.drive, true, true);
    ASSERT_EQ(e.normal, NormalLaw::hertz_material);
    const LoopCheck k = check_one_step(r.final_state, e, set, loop);
    ASSERT_GT(k.contacts, 300u);
    EXPECT_GT(k.scale, 0.0);
    EXPECT_LT(k.worst_force, 1e-12 * k.scale) << k.loop << ", mu = " << mu;
    EXPECT_LT(k.worst_torque, 1e-12 * k.scale) << k.loop << ", mu = " << mu;
  }
}

#if DILATANCY_HAVE_AVX512_LOOP
// The AVX-512 pair loop takes r and 1/r from a refined reciprocal-root estimate instead of the
// divider: both must stay within a relative 4 × 2⁻⁵² (a few units in the last place) of the
// correctly rounded values, over the distances a contact sees and beyond (and 1/r = 1 at
// r = 0, as in the portable loop).
[[gnu::target("arch=x86-64-v4"), gnu::noinline]] void root_block(const double* r2, double* r,
                                                                  double* inv) {
  root_and_inverse_avx512(r2, r, inv);
}

TEST(PairLoops, RootAndInverseOfTheVectorLoopAreWithinFourUlp) {
  if (!avx512_available()) GTEST_SKIP() << "no AVX-512 on this CPU";
  Random rng(3);
  double worst_r = 0, worst_inv = 0;  // relative, in units of 2⁻⁵²
  for (int block = 0; block < 20000; ++block) {
    alignas(64) double r2[8], r[8], inv[8];
    for (double& v : r2) v = std::pow(10.0, -8 + 10 * rng.uniform());  // r from 1e-4 to 10
    root_block(r2, r, inv);
    for (int l = 0; l < 8; ++l) {
      const double exact = std::sqrt(r2[l]), exact_inv = 1.0 / exact;
      worst_r = std::max(worst_r, std::fabs(r[l] - exact) / (exact * 0x1p-52));
      worst_inv = std::max(worst_inv, std::fabs(inv[l] - exact_inv) / (exact_inv * 0x1p-52));
    }
  }
  std::printf("worst relative error over 160000 values: r %.2f, 1/r %.2f (units of 2^-52)\n", worst_r, worst_inv);
  EXPECT_LE(worst_r, 4.0);
  EXPECT_LE(worst_inv, 4.0);
  alignas(64) double zero[8] = {}, r[8], inv[8];
  root_block(zero, r, inv);
  for (int l = 0; l < 8; ++l) {
    EXPECT_EQ(r[l], 0.0);
    EXPECT_EQ(inv[l], 1.0);
  }
}
#endif

}  // namespace
}  // namespace dilatancy
