// Friction: the Coulomb bound in a sheared packing, stick and slip of a disk on a flat floor,
// rolling without slipping, and the spin-down of a spinning disk, against Newton's laws for a
// disk (I = m d²/8) on a plane.
#include <gtest/gtest.h>

#include <cmath>

#include "scenes.hpp"

namespace dilatancy {
namespace {

constexpr double kMu = 0.5;
constexpr double kG = 1e-3;

// Along t = ẑ × n with n = +y (disk above the floor): slip velocity of the disk's lowest
// point relative to the (resting) floor is  c_t = −v_x − R ω.
double contact_slip(const State& s) {
  const auto& p = s.particles;
  return -p.ux[0] - p.radius[0] * p.spin[0];
}

ContactForce floor_contact(const SceneSetup& s) {
  const auto contacts = contact_forces(s.state, s.effects, s.settings);
  EXPECT_EQ(contacts.size(), 1u);
  return contacts.empty() ? ContactForce{} : contacts.front();
}

TEST(Friction, CoulombBoundHoldsAtEveryStepOfAShearedPacking) {
  ProtocolResult r = run_protocol(testing::one_fast_cycle(100, 0.3, 0.2));
  SceneSetup s{std::move(r.final_state), r.shear_effects, r.final_settings};
  long long sliding_seen = 0, contacts_seen = 0;
  for (int step = 0; step < 4000; ++step) {
    const ContactObservation obs = testing::step_once(s);
    contacts_seen += obs.contacts;
    sliding_seen += obs.sliding;
    ASSERT_LE(obs.max_coulomb_excess, 1e-15) << "|f_t| > mu |f_n| at step " << step;
  }
  EXPECT_GT(contacts_seen, 0);
  EXPECT_GT(sliding_seen, 0) << "the check is empty if nothing slides";
  std::printf("contacts seen %lld, sliding %lld (%.1f %%)\n", contacts_seen, sliding_seen,
              100.0 * sliding_seen / contacts_seen);
}

// At the paper's Δt the friction of a relaxed packing must settle, not chatter: with the spin
// extrapolated like the translation (see stepper.hpp) 85 % of contacts flipped the sign of
// f_t every step and the disks kept a rotational energy as large as the elastic one.
TEST(Friction, RelaxedPackingAtThePapersStepDoesNotChatter) {
  ProtocolParams p = testing::one_fast_cycle(400, 0.5, 0.0);
  p.growth_steps = 4000;
  ProtocolResult r = run_protocol(p);
  State& s = r.final_state;
  const auto before = contact_forces(s, r.shear_effects, r.final_settings);
  StepSums sums;
  advance(s, r.shear_effects, r.final_settings, 1, sums);
  const auto after = contact_forces(s, r.shear_effects, r.final_settings);
  std::size_t compared = 0, flips = 0;
  for (std::size_t k = 0; k < std::min(before.size(), after.size()); ++k) {
    if (before[k].i != after[k].i || before[k].j != after[k].j) continue;
    ++compared;
    flips += before[k].tangential * after[k].tangential < 0;
  }
  double rotational = 0;
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    rotational += 0.5 * s.particles.spin[i] * s.particles.spin[i] / s.particles.inv_inertia[i];
  rotational /= s.n_bulk;
  std::printf("%zu contacts compared, %zu flipped sign; rotational energy per disk %.3g\n", compared,
              flips, rotational);
  ASSERT_GT(compared, 300u);
  EXPECT_LT(flips, compared / 20);
  EXPECT_LT(rotational, 1e-4 * p.pressure * p.pressure);
}

// A horizontal body force F on a disk resting on a floor (weight m g): rolling without
// slipping needs friction F/3 (a = 2F/3m for I = m R²/2), so it sticks for F < 3 μ m g.
TEST(Friction, ContactBelowTheCoulombLimitSticks) {
  Scene sc = testing::disk_on_floor(kMu, kG, 0.01);
  sc.gravity_x = 1.5 * kMu * kG;  // F = 1.5 μ m g: needs friction 0.5 μ m g
  SceneSetup s = prepare_scene(sc);
  for (int step = 0; step < 2000; ++step) testing::step_once(s);
  const ContactForce c = floor_contact(s);
  EXPECT_FALSE(c.sliding);
  EXPECT_NEAR(std::fabs(c.tangential), sc.gravity_x / 3, 0.02 * sc.gravity_x / 3);
  EXPECT_LT(std::fabs(c.tangential), kMu * std::fabs(c.normal));
  // The disk rolls: acceleration 2F/(3m), no slip at the contact.
  const double v0 = s.state.particles.vx[0];
  for (int step = 0; step < 1000; ++step) testing::step_once(s);
  const double accel = (s.state.particles.vx[0] - v0) / (1000 * 0.01);
  EXPECT_NEAR(accel, 2 * sc.gravity_x / 3, 0.01 * 2 * sc.gravity_x / 3);
  EXPECT_LT(std::fabs(contact_slip(s.state)), 1e-3 * std::fabs(s.state.particles.vx[0]));
}

TEST(Friction, ContactPastTheCoulombLimitSlidesAtTheLimit) {
  Scene sc = testing::disk_on_floor(kMu, kG, 0.01);
  sc.gravity_x = 6 * kMu * kG;  // F = 6 μ m g: would need 2 μ m g to roll
  SceneSetup s = prepare_scene(sc);
  for (int step = 0; step < 200; ++step) testing::step_once(s);
  const ContactForce c = floor_contact(s);
  EXPECT_TRUE(c.sliding);
  EXPECT_NEAR(std::fabs(c.tangential), kMu * std::fabs(c.normal), 1e-12);
  EXPECT_NEAR(std::fabs(c.normal), kG, 0.01 * kG);
  // Translation: a = (F − μ m g)/m; rotation: α = μ m g R / I = 2 μ g / R.
  const double v0 = s.state.particles.vx[0], w0 = s.state.particles.spin[0];
  const int steps = 500;
  for (int step = 0; step < steps; ++step) testing::step_once(s);
  const double t = steps * 0.01;
  EXPECT_NEAR((s.state.particles.vx[0] - v0) / t, sc.gravity_x - kMu * kG, 0.01 * kMu * kG);
  EXPECT_NEAR(std::fabs(s.state.particles.spin[0] - w0) / t, 2 * kMu * kG / 0.5, 0.01 * 2 * kMu * kG / 0.5);
  EXPECT_GT(std::fabs(contact_slip(s.state)), 1e-3);
}

TEST(Friction, RollingWithoutSlippingKeepsZeroSlip) {
  Scene sc = testing::disk_on_floor(kMu, kG, 0.05);
  // The floor is a disk of diameter 1e5, so start 1 before its top and roll 2 units over it:
  // at the mirror point energy conservation returns the starting speed.
  sc.particles[0].x -= 1.0;
  sc.particles[0].vx = 0.01;
  sc.particles[0].spin = -0.01 / 0.5;  // ω = −v/R
  SceneSetup s = prepare_scene(sc);
  double worst = 0;
  for (int step = 0; step < 4000; ++step) {
    testing::step_once(s);
    worst = std::max(worst, std::fabs(contact_slip(s.state)));
  }
  EXPECT_LT(worst, 1e-6 * 0.01);  // a millionth of the rolling speed
  EXPECT_NEAR(s.state.particles.x[0], sc.particles[0].x + 2.0, 1e-3);
  EXPECT_NEAR(s.state.particles.vx[0], 0.01, 1e-7) << "rolling loses no energy";
}

TEST(Friction, SpinningDiskPressedOnAWallLosesSpinAtTheFrictionTorqueRate) {
  const double w0 = 0.1, radius = 0.5;
  Scene sc = testing::disk_on_floor(kMu, kG, 0.01);
  sc.particles[0].spin = w0;
  SceneSetup s = prepare_scene(sc);
  // Sliding: dω/dt = −μ m g R / I = −4 μ g / d; it rolls once v + ωR = 0, at
  // t* = ω0 R / (3 μ g) ≈ 33, with ω = ω0/3 and v = −ω0 R/3 from then on.
  auto run_to = [&](double t) {
    while (s.state.time < t - 1e-9) testing::step_once(s);
    return s.state.particles.spin[0];
  };
  const double w_a = run_to(5.0), w_b = run_to(25.0);
  const double rate = (w_a - w_b) / 20.0;
  std::printf("spin-down rate %.6e, expected 4 mu g / d = %.6e\n", rate, 4 * kMu * kG / 1.0);
  EXPECT_NEAR(rate, 4 * kMu * kG / 1.0, 0.005 * 4 * kMu * kG);
  run_to(80.0);
  EXPECT_NEAR(s.state.particles.spin[0], w0 / 3, 0.01 * w0 / 3);
  EXPECT_NEAR(s.state.particles.vx[0], -w0 * radius / 3, 0.01 * w0 * radius / 3);
}

}  // namespace
}  // namespace dilatancy
