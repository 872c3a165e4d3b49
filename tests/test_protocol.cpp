// The paper's protocol at reduced size: walls at constant pressure, a full run, determinism,
// and the μ = 0 specialisation against the general frictional path.
#include <gtest/gtest.h>

#include <numbers>

#include <cmath>

#include "dilatancy/drivers/pressure_control.hpp"
#include "dilatancy/stroboscopic.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

ProtocolParams small_run(double mu, double gamma) {
  ProtocolParams p;
  p.n = 400;
  p.mu = mu;
  p.pressure = 2e-3;
  p.gamma = gamma;
  p.frequency = 0.01;  // 2000 steps per cycle
  p.transient_cycles = 2;
  p.measured_cycles = 3;
  p.growth_steps = 4000;
  p.samples_per_cycle = 50;
  return p;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

TEST(Protocol, WallPressureAveragesToTheImposedPressureOnceRelaxed) {
  for (double pressure : {2e-3, 2e-4}) {
    ProtocolParams p = small_run(0.5, 0.0);  // no shear: the walls only hold the pressure
    p.pressure = pressure;
    const ProtocolResult r = run_protocol(p);
    ASSERT_TRUE(r.relaxation.converged) << "P = " << pressure;
    const double top = mean(r.series.pressure_top), bottom = mean(r.series.pressure_bottom);
    std::printf("P = %g: time-averaged P_w top %.6g, bottom %.6g over %zu samples\n", pressure, top,
                bottom, r.series.time.size());
    EXPECT_NEAR(top, pressure, 0.02 * pressure);
    EXPECT_NEAR(bottom, pressure, 0.02 * pressure);
    EXPECT_NEAR(r.delta_phi, 0.0, 1e-4) << "without shear the packing must not move";
  }
}

TEST(Protocol, ReducedRunFinishesWithFiniteResults) {
  const ProtocolParams p = small_run(0.5, 0.1);
  const ProtocolResult r = run_protocol(p);
  EXPECT_TRUE(r.relaxation.converged);
  EXPECT_TRUE(std::isfinite(r.delta_phi));
  EXPECT_TRUE(std::isfinite(r.delta_phi_err));
  EXPECT_GT(r.phi0, 0.78);
  EXPECT_LT(r.phi0, 0.87);
  EXPECT_EQ(r.phi_cycles.size(), 3u);
  EXPECT_EQ(r.transient_phi_cycles.size(), 2u);
  EXPECT_EQ(r.series.time.size(), 5u * 50u);
  EXPECT_TRUE(std::isfinite(r.storage_modulus + r.loss_modulus));
  EXPECT_TRUE(r.shear_effects.oscillation && r.shear_effects.pressure);
  for (std::size_t k = 0; k < r.series.time.size(); ++k) {
    ASSERT_TRUE(std::isfinite(r.series.phi[k] + r.series.shear_stress[k] + r.series.kinetic_energy[k] +
                              r.series.coordination[k] + r.series.sliding_fraction[k]));
    EXPECT_GE(r.series.sliding_fraction[k], 0.0);
    EXPECT_LE(r.series.sliding_fraction[k], 1.0);
  }
  // The cycle ends fall on Ωt = 2nπ.
  const double period = 1.0 / p.frequency;
  EXPECT_NEAR(r.series.time[50 * 3 - 1], 3 * period, p.dt);
  std::printf("phi0 %.5f, delta_phi %.3e +- %.1e, G' %.4g, G'' %.4g, %lld steps in %.2f s\n", r.phi0,
              r.delta_phi, r.delta_phi_err, r.storage_modulus, r.loss_modulus, r.steps, r.wall_time_s);
}

// Slow enough to be quasi-static (at frequency 0.01 a 20-d0 box responds inertially and G′
// may come out negative), small enough to be elastic: G′ > 0 and G″ ≪ G′.
TEST(Protocol, SmallStrainResponseIsElastic) {
  ProtocolParams p = small_run(0.5, 1e-4);
  p.frequency = 1e-3;
  p.transient_cycles = 1;
  p.measured_cycles = 2;
  const ProtocolResult r = run_protocol(p);
  std::printf("gamma 1e-4: G' %.4g, G'' %.4g\n", r.storage_modulus, r.loss_modulus);
  EXPECT_GT(r.storage_modulus, 0.0);
  EXPECT_LT(std::fabs(r.loss_modulus), 0.2 * r.storage_modulus);
}

TEST(Protocol, SameParametersGiveTheSameBits) {
  ProtocolParams p = small_run(0.3, 0.05);
  p.transient_cycles = 1;
  p.measured_cycles = 2;
  const ProtocolResult a = run_protocol(p), b = run_protocol(p);
  EXPECT_EQ(a.phi0, b.phi0);
  EXPECT_EQ(a.phi_cycles, b.phi_cycles);
  EXPECT_EQ(a.series.shear_stress, b.series.shear_stress);
  EXPECT_EQ(a.final_state.particles.x, b.final_state.particles.x);
  EXPECT_EQ(a.final_state.pairs.history, b.final_state.pairs.history);
  p.seed = 2;
  const ProtocolResult c = run_protocol(p);
  EXPECT_NE(a.final_state.particles.x, c.final_state.particles.x) << "the seed must matter";
}

TEST(Protocol, FrictionlessSpecialisationMatchesTheGeneralPathAtZeroFriction) {
  ProtocolParams p = small_run(0.0, 0.1);
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  ProtocolResult r = run_protocol(p);
  ASSERT_EQ(r.shear_effects.tangential, TangentialLaw::none);
  State special = r.final_state, general = r.final_state;
  EffectSet general_effects = r.shear_effects;
  general_effects.tangential = TangentialLaw::cundall_strack;  // μ = 0 through the friction law
  StepSums sa, sb;
  advance(special, r.shear_effects, r.final_settings, 3000, sa);
  advance(general, general_effects, r.final_settings, 3000, sb);
  double worst = 0;
  for (std::size_t i = 0; i < special.n_bulk; ++i) {
    worst = std::max(worst, std::fabs(special.particles.x[i] - general.particles.x[i]));
    worst = std::max(worst, std::fabs(special.particles.y[i] - general.particles.y[i]));
    EXPECT_EQ(general.particles.spin[i], 0.0) << "no torque may act at mu = 0";
  }
  std::printf("largest position difference after 3000 steps: %.3e\n", worst);
  EXPECT_LE(worst, 1e-12);
  EXPECT_NEAR(sa.shear_stress, sb.shear_stress, 1e-12 * std::fabs(sa.shear_stress));
}

// The preparation readings (issue 14). A frictionless relaxation makes φ0 a function of P̂ and
// the seed alone — the paper's notation φ0(P̂) — so runs that differ only in μ share it bit
// for bit, and it equals the φ0 of a run at μ = 0.
TEST(Protocol, FrictionlessRelaxationGivesOnePhi0ForEveryMu) {
  ProtocolParams p = small_run(0.0, 0.01);
  p.relax_friction = 0;
  const double phi0_frictionless = run_protocol(p).phi0;
  std::vector<double> frictional;
  for (double mu : {0.1, 1.0}) {
    p.mu = mu;
    p.relax_friction = 0;
    EXPECT_EQ(run_protocol(p).phi0, phi0_frictionless) << "mu = " << mu;
    p.relax_friction = 1;
    frictional.push_back(run_protocol(p).phi0);
  }
  std::printf("phi0: frictionless relaxation %.6f; with friction mu = 0.1: %.6f, mu = 1: %.6f\n",
              phi0_frictionless, frictional[0], frictional[1]);
  // With friction the packing jams looser than without (friction adds constraints).
  EXPECT_LT(frictional[1], phi0_frictionless);
}

TEST(Protocol, FrictionalGrowthAtZeroMuIsTheDefaultRun) {
  ProtocolParams p = small_run(0.0, 0.01);
  const ProtocolResult plain = run_protocol(p);
  p.growth_friction = 1;
  const ProtocolResult grown = run_protocol(p);
  EXPECT_EQ(grown.phi0, plain.phi0);
  EXPECT_EQ(grown.delta_phi, plain.delta_phi);
  // At μ = 1 friction during the growth changes the packing.
  p.mu = 1.0;
  const double frictionless_growth = [&] { ProtocolParams q = p; q.growth_friction = 0; return run_protocol(q).phi0; }();
  EXPECT_NE(run_protocol(p).phi0, frictionless_growth);
}

// What φ_ini counts (issue 29): the box made for it, against the densities computed by hand from
// the bulk's area A_b = (N/4)(π/4)(1 + 0.81 + 0.64 + 0.49), N_w and L_y. Eq. (10)'s reading
// (the default) counts N_w wall disks; the bulk-only one makes the box smaller; the reachable
// strip's one gives the same bulk density φ_ini between the walls' inner edges at every N.
TEST(Protocol, PhiIniRegionSetsTheBoxForEachReading) {
  for (int n : {500, 4000}) {
    ProtocolParams p;
    p.n = n;
    const double a_bulk = (n / 4) * std::numbers::pi / 4 * (1 + 0.81 + 0.64 + 0.49);
    const int n_w = protocol_wall_disks(n, p.phi_ini);
    const double a_wall = n_w * std::numbers::pi / 4;
    double height[3];
    for (int region = 0; region <= 2; ++region) {
      p.phi_ini_region = region;
      const State s = make_protocol_state(p);
      height[region] = s.box.ly;
      EXPECT_EQ(s.box.lx, n_w) << "L0 = N_w d0 whatever the reading";
      const double counted = region == 0 ? (a_bulk + a_wall) / (n_w * s.box.ly)
                             : region == 1 ? a_bulk / (n_w * s.box.ly)
                                           : a_bulk / (n_w * (s.box.ly - 1.0));
      EXPECT_NEAR(counted, 0.82, 1e-12) << "n = " << n << ", region " << region;
    }
    // The bulk alone over the same fraction needs less height; over the reachable strip d0 more.
    EXPECT_LT(height[1], height[0]);
    EXPECT_NEAR(height[2] - height[1], 1.0, 1e-12);
    // Reachable-strip density of eq. (10)'s box: the wall term nearly matches the excluded strip.
    const double reachable_eq10 = a_bulk / (n_w * (height[0] - 1.0));
    std::printf("n = %d: N_w = %d, L_y = %.4f (eq. 10), %.4f (bulk), %.4f (reachable); eq. (10)'s box holds the bulk at "
                "%.4f of the strip it reaches, the bulk-only box at %.4f\n",
                n, n_w, height[0], height[1], height[2], reachable_eq10, a_bulk / (n_w * (height[1] - 1.0)));
  }
  ProtocolParams p;
  p.phi_ini_region = 3;
  try {
    validate(p);
    ADD_FAILURE() << "phi_ini_region = 3 was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "phi_ini_region");
  }
}

TEST(Protocol, RelaxationTakesAtLeastItsMinimumSteps) {
  ProtocolParams p = small_run(0.5, 0.0);
  p.measured_cycles = 1;
  p.transient_cycles = 0;
  const long long plain = run_protocol(p).relaxation.steps;
  p.relax_min_steps = plain + 25000;
  const Relaxation r = run_protocol(p).relaxation;
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.steps, p.relax_min_steps);
  EXPECT_LT(r.steps, p.relax_min_steps + 10000);  // stops at the first window past it
  p.relax_min_steps = p.relax_max_steps + 1;
  try {
    validate(p);
    ADD_FAILURE() << "relax_min_steps above relax_max_steps was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "relax_min_steps");
  }
}

// How P is applied (issue 29): a ramp P̂ min(1, t/K) over the relaxation's first K steps. The
// applied pressure is linear in the step; the relaxation outlasts the ramp and ends relaxed at
// the full P̂ (the walls' time-averaged pressure, as for the sudden step); K = 0 is the sudden
// step, bit for bit; a ramp longer than the relaxation may be is refused.
TEST(Protocol, PressureRampRisesLinearlyAndTheRelaxationOutlastsIt) {
  ProtocolParams p = small_run(0.5, 0.0);
  p.measured_cycles = 1;
  p.transient_cycles = 0;
  EXPECT_EQ(applied_pressure(p, 0), p.pressure);  // no ramp: in full from the first step
  p.pressure_ramp_steps = 80000;
  EXPECT_EQ(applied_pressure(p, 0), 0.0);
  EXPECT_DOUBLE_EQ(applied_pressure(p, 20000), 0.25 * p.pressure);
  EXPECT_DOUBLE_EQ(applied_pressure(p, 40000), 0.5 * p.pressure);
  EXPECT_DOUBLE_EQ(applied_pressure(p, 80000), p.pressure);
  EXPECT_DOUBLE_EQ(applied_pressure(p, 1e6), p.pressure);

  ProtocolParams step = p;
  step.pressure_ramp_steps = 0;
  const ProtocolResult sudden = run_protocol(step);
  const ProtocolResult ramped = run_protocol(p);
  ASSERT_TRUE(sudden.relaxation.converged);
  ASSERT_TRUE(ramped.relaxation.converged);
  std::printf("relaxation: sudden step %lld steps, phi0 %.6f; ramp over %lld steps: %lld steps, phi0 %.6f\n",
              sudden.relaxation.steps, sudden.phi0, p.pressure_ramp_steps, ramped.relaxation.steps, ramped.phi0);
  EXPECT_LT(sudden.relaxation.steps, p.pressure_ramp_steps) << "the test needs a ramp longer than the step's relaxation";
  EXPECT_GE(ramped.relaxation.steps, p.pressure_ramp_steps);
  EXPECT_NEAR(ramped.relaxation.pressure_top, p.pressure, 0.01 * p.pressure);
  EXPECT_NEAR(ramped.relaxation.pressure_bottom, p.pressure, 0.01 * p.pressure);
  EXPECT_NEAR(mean(ramped.series.pressure_top), p.pressure, 0.02 * p.pressure);

  ProtocolParams absent = step;  // the default is the step, the same bits
  EXPECT_EQ(run_protocol(absent).phi0, sudden.phi0);

  p.pressure_ramp_steps = p.relax_max_steps + 1;
  try {
    validate(p);
    ADD_FAILURE() << "a ramp longer than relax_max_steps was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "pressure_ramp_steps");
  }
}

// ξ_d of eq. (2): a wall that nothing touches obeys m_w dv/dt = −P L0 − ξ_d v, so under the
// symplectic Euler step v_k = v∞ (1 − (1 − ξ_d Δt/m_w)^k), v∞ = −P L0/ξ_d, which tends to the
// exact v∞ (1 − e^{−ξ_d t/m_w}) as Δt → 0. The protocol's walls carry the parameter.
TEST(Protocol, WallDampingIsEqTwosXiD) {
  for (double xi : {1.0, 19.0}) {
    Walls w;
    w.mass = 20;
    w.damping = xi;
    w.fy_top = w.fy_bottom = 0;
    Box box;
    box.lx = 20;
    DriveParams d;
    d.pressure = 2e-3;
    const double dt = 0.05;
    const int steps = 400;
    for (int k = 0; k < steps; ++k) PressureControl::advance(w, box, d, dt);
    const double v_inf = -d.pressure * box.lx / xi;
    const double discrete = v_inf * (1 - std::pow(1 - xi * dt / w.mass, steps));
    const double exact = v_inf * (1 - std::exp(-xi * steps * dt / w.mass));
    EXPECT_NEAR(w.v_top, discrete, 1e-12 * std::fabs(v_inf)) << "xi_d = " << xi;
    EXPECT_NEAR(w.v_bottom, -discrete, 1e-12 * std::fabs(v_inf)) << "xi_d = " << xi;
    EXPECT_NEAR(w.v_top, exact, 0.03 * std::fabs(v_inf)) << "xi_d = " << xi;
  }
  ProtocolParams p;
  p.n = 500;
  EXPECT_EQ(make_protocol_state(p).walls.damping, 1.0) << "the paper's xi_d = xi_n = 1 by default";
  p.wall_damping = 19;
  EXPECT_EQ(make_protocol_state(p).walls.damping, 19.0);
  p.wall_damping = -1;
  try {
    validate(p);
    ADD_FAILURE() << "a negative wall_damping was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "wall_damping");
  }
}

}  // namespace
}  // namespace dilatancy

namespace dilatancy {
namespace {

// The stroboscopic displacement's arithmetic (stroboscopic.hpp) on frames made by hand: a disk
// that crosses the periodic boundary moves by its minimum image; a uniform compression of the
// box moves nobody (non-affine); the fraction counts who moved past the tolerance.
TEST(Stroboscopic, DisplacementIsNonAffineAndPeriodicInX) {
  StroboscopicFrame a;
  a.lx = 10;
  a.y_bottom = -5;
  a.height = 10;
  a.x = {9.9, 2.0, 5.0, 7.0};
  a.y = {0.0, -4.0, 4.0, 1.0};
  StroboscopicFrame b = a;
  b.x[0] = 0.4;  // 9.9 → 10.4: across the period, Δx = 0.5
  const StroboscopicStep s = stroboscopic_step(a, b);
  EXPECT_NEAR(s.msd, 0.25 / 4, 1e-12);
  EXPECT_DOUBLE_EQ(s.irreversible_fraction, 0.25);
  // The walls close in by 1 %: every height scales with them, no one moved.
  StroboscopicFrame c = a;
  c.height = 9.9;
  c.y_bottom = -4.95;
  for (double& y : c.y) y = c.y_bottom + (y - a.y_bottom) * 0.99;
  const StroboscopicStep affine = stroboscopic_step(a, c);
  EXPECT_LT(affine.msd, 1e-24);
  EXPECT_EQ(affine.irreversible_fraction, 0.0);
  // Just inside and just past the tolerance.
  StroboscopicFrame d = a;
  d.x[1] += 0.99 * kReturnTolerance;
  d.y[2] += 1.01 * kReturnTolerance;
  EXPECT_DOUBLE_EQ(stroboscopic_step(a, d).irreversible_fraction, 0.25);
}

// A packing with a known answer. Unsheared (γ0,eff = 0, the control) a few disks still move
// between cycles — rattlers, held by no contact, and the packing's slow creep: the reversible
// floor (measured: 0.5 % of 400 disks past 0.01 d0, a mean square of 1e-6 d0²). Sheared far
// below yielding (γ0,eff = 1e-5, the paper's linear regime) the displacement stays on that
// floor; far above it (γ0,eff = 0.5) most disks do not come back. One value per measured cycle.
TEST(Stroboscopic, DisksComeBackBelowYieldingAndNotFarAboveIt) {
  ProtocolParams p = small_run(1.0, 0.0);
  const ProtocolResult control = run_protocol(p);
  p.gamma = 1e-5;
  const ProtocolResult below = run_protocol(p);
  p.gamma = 0.5;
  const ProtocolResult above = run_protocol(p);
  for (const ProtocolResult* r : {&control, &below, &above}) {
    ASSERT_EQ(r->stroboscopic_msd_cycles.size(), static_cast<std::size_t>(p.measured_cycles));
    ASSERT_EQ(r->irreversible_fraction_cycles.size(), static_cast<std::size_t>(p.measured_cycles));
    EXPECT_DOUBLE_EQ(r->stroboscopic_msd, mean(r->stroboscopic_msd_cycles));
  }
  std::printf("unsheared: msd %.3g d0^2, irreversible %.3g; gamma 1e-5: %.3g, %.3g; gamma 0.5: %.3g, %.3g\n",
              control.stroboscopic_msd, control.irreversible_fraction, below.stroboscopic_msd,
              below.irreversible_fraction, above.stroboscopic_msd, above.irreversible_fraction);
  EXPECT_LT(control.stroboscopic_msd, 0.1 * kReturnTolerance * kReturnTolerance) << "the floor is small";
  EXPECT_LT(control.irreversible_fraction, 0.02);
  EXPECT_LT(below.stroboscopic_msd, 2 * control.stroboscopic_msd);
  EXPECT_LE(below.irreversible_fraction, control.irreversible_fraction + 0.01);
  EXPECT_GT(above.stroboscopic_msd, 1e4 * control.stroboscopic_msd);
  EXPECT_GT(above.irreversible_fraction, 0.5);
  // Without transient cycles the first measured cycle starts at the shear's start.
  p.transient_cycles = 0;
  p.measured_cycles = 2;
  EXPECT_EQ(run_protocol(p).stroboscopic_msd_cycles.size(), 2u);
}

}  // namespace
}  // namespace dilatancy
