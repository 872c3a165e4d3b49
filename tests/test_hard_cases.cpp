// Hard cases (issue 6), at reduced size: the corners of the parameter space, the time step near
// its bound, the overdamped smallest pair, walls started far from the packing, a dense start,
// μ > 1, and a long run. Every protocol run must end with finite numbers, every disk between
// the walls, overlaps below a stated bound and the walls holding the imposed pressure.
//
// Scale. N = 128 (L0 = N_w d0 = 9 d0), one transient and two measured cycles. The frequency is
// chosen per regime (hard_run):
//  * Large strain (γ0 = 1): by the inertial number I = γ0 Ω d0 sqrt(ρ/P̂), ρ ≈ 1.05 m0/d0² (φ
//    times the disks' 4/π). The paper's hardest corner (γ0 = 1, P̂ = 2e-5, Ω/2π = 1e-4) has
//    I ≈ 0.15, and I, not the box size, decides whether the walls can hold the packing. So
//    Ω/2π = 1e-4 at P̂ = 2e-5 and 1e-3 at P̂ = 2e-3 (both I ≈ 0.15); the walls' speed
//    A Ω = (L0/2) Ω is then 2.8e-3 and 0.028 d0 per unit time, below 0.1. (At Ω/2π = 2e-3,
//    γ0 = 1 and P̂ = 2e-5 give I ≈ 3: the packing turns into a gas, the walls lose it and their
//    mean pressure is off by up to a factor 3, measured — a too-fast drive, not a defect.)
//  * Small strain (γ0 ≤ 2e-6, and γ0 = 0 as their baseline): Ω/2π = 2e-4, a period of 5000,
//    well above the period of the box's lowest shear mode, 4 L0 / sqrt(G′/ρ) ≈ 210 for
//    G′ = 0.03 (at Ω/2π = 2e-3 a frictionless packing's fitted G′ came out 9 % low).
//  * γ0 = 0.1: Ω/2π = 2e-3 (I = 0.03 at P̂ = 2e-3).
//
// Run time (Release, one core of the project's shared 2-core VM): 22–28 s as one process (runs
// shared by several tests are cached), 29–34 s under ctest (one process per test); the disabled
// tests not counted (4 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <functional>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include <dilatancy/moduli.hpp>
#include <dilatancy/stability.hpp>

#include "scenes.hpp"
#include "field_of.hpp"

namespace dilatancy {
namespace {

using testing::field_of;

}  // namespace
namespace {

// ---- what every run is checked for -------------------------------------------------------

// Largest δ/d_ij over all touching pairs, bulk–bulk and bulk–wall, from the positions by brute
// force (independent of the pair list), and how many bulk disks touch each wall.
struct Overlaps {
  double largest = 0;
  long long contacts = 0;
  int bottom_wall_contacts = 0, top_wall_contacts = 0;
  // Smallest surface distance r − d_ij from a bulk disk to each wall's disks (< 0: touching).
  double bottom_wall_gap = 1e300, top_wall_gap = 1e300;
};

Overlaps overlaps_of(const State& s) {
  const auto& p = s.particles;
  const double lx = s.box.lx;
  const std::size_t nb = s.n_bulk, nw = static_cast<std::size_t>(s.walls.disks_per_wall);
  Overlaps o;
  for (std::size_t i = 0; i < nb; ++i) {
    bool bottom = false, top = false;
    for (std::size_t j = i + 1; j < s.n_total(); ++j) {
      double dx = p.x[i] - p.x[j];
      dx -= lx * std::round(dx / lx);
      double dy = p.y[i] - p.y[j];
      if (!s.walls.present) dy -= s.box.ly * std::round(dy / s.box.ly);
      const double dij = p.radius[i] + p.radius[j];
      const double r = std::sqrt(dx * dx + dy * dy);
      if (j >= nb && j < nb + nw) o.bottom_wall_gap = std::min(o.bottom_wall_gap, r - dij);
      if (j >= nb + nw) o.top_wall_gap = std::min(o.top_wall_gap, r - dij);
      if (r > dij) continue;
      ++o.contacts;
      o.largest = std::max(o.largest, (dij - r) / dij);
      if (j >= nb && j < nb + nw) bottom = true;
      if (j >= nb + nw) top = true;
    }
    o.bottom_wall_contacts += bottom;
    o.top_wall_contacts += top;
  }
  return o;
}

// Positions, velocities, spins and forces of every disk (wall disks too), the walls' fields
// and φ are finite, and every bulk disk lies strictly between the two wall rows.
void expect_healthy(const State& s, const std::string& what) {
  const auto& p = s.particles;
  for (std::size_t i = 0; i < s.n_total(); ++i) {
    const double sum = p.x[i] + p.y[i] + p.vx[i] + p.vy[i] + p.ux[i] + p.uy[i] + p.spin[i] +
                       p.force[i].fx() + p.force[i].fy() +
                       -p.radius[i] * p.force[i].ft_sum();
    EXPECT_TRUE(std::isfinite(sum)) << what << ": disk " << i;
  }
  EXPECT_TRUE(std::isfinite(area_fraction(s))) << what;
  if (!s.walls.present) return;
  const Walls& w = s.walls;
  EXPECT_TRUE(std::isfinite(w.y_bottom + w.y_top + w.v_bottom + w.v_top + w.fx_bottom +
                            w.fy_bottom + w.fx_top + w.fy_top))
      << what;
  for (std::size_t i = 0; i < s.n_bulk; ++i) {
    EXPECT_GT(p.y[i], w.y_bottom) << what << ": disk " << i << " below the bottom wall";
    EXPECT_LT(p.y[i], w.y_top) << what << ": disk " << i << " above the top wall";
  }
}

double mean_of(const std::vector<double>& v, std::size_t from = 0, std::size_t to = SIZE_MAX) {
  to = std::min(to, v.size());
  double s = 0;
  for (std::size_t k = from; k < to; ++k) s += v[k];
  return s / static_cast<double>(to - from);
}

// Bound on the largest relative overlap δ/d_ij of a run.
//  * Static part 20 P̂: a contact carries about P̂ d0 (the pressure times a disk's width), so
//    δ/d ~ P̂ /kn; the largest force of a small packing is a few times the mean (measured: 3–7 P̂
//    quasi-statically over the corners).
//  * Dynamic part 0.7 A Ω: a pair meeting at relative speed v overlaps by at most
//    v sqrt(m_eff/kn) (undamped), i.e. δ/d ≤ 0.35 v for the stiffest, 0.7–0.7 pair; the largest
//    relative speed the drive imposes is 2 A Ω, two disks carried by opposite walls.
// Both well below the 25 % at which the engine stops a run (StepSettings::max_overlap).
double overlap_bound(const ProtocolResult& r) {
  const ProtocolParams& p = r.params;
  const double wall_speed = p.gamma * r.l0 / 2 * 2 * std::numbers::pi * p.frequency;
  return 20 * p.pressure + 0.7 * wall_speed;
}

// Tolerance on the walls' time-averaged pressure over the measured cycles.
//  * P̂ = 2e-3: 2 % (measured ≤ 0.8 % at γ0 = 1 over seeds 1–4 and 7, ≤ 0.3 % at γ0 = 0.1,
//    1e-6 at γ0 = 1e-6).
//  * P̂ = 2e-5: 10 %. At γ0 = 1 one transient cycle does not bring the packing to a steady
//    state: it is still dilating or compacting, and a wall that drifts at mean speed ⟨v⟩ reads
//    P̂ + ξ_d⟨v⟩/L0 on average (eq. (2) averaged). Measured over seeds 1–4 and 7: up to 5.7 %.
//    The drift itself is checked exactly by expect_pressure_balance, so this bound only says
//    the state is close to steady; small strains reach 1e-5.
double pressure_tolerance(const ProtocolParams& p) { return p.pressure >= 2e-3 ? 0.02 : 0.10; }

// Eq. (2) averaged over the measured cycles, both walls added:
//   ⟨P_w^+⟩ + ⟨P_w^−⟩ − 2P̂ = [ξ_d ΔL_y + m_w Δ(v^+ − v^−)] / (L0 T),
// with ΔL_y the change of the wall gap over the window T. L_y is read from φ (eq. (10):
// φ L_y is constant). The inertia term is bounded by the walls' speeds (|Δv| ≤ 2 max|v|, with
// the final wall speeds standing for max|v|); the test allows 1 % P̂ besides it (measured
// mismatch ≤ 0.2 % P̂, at γ0 = 1; 1e-7 P̂ or less at small strain).
void expect_pressure_balance(const ProtocolResult& r, const std::string& what) {
  const ProtocolParams& p = r.params;
  const State& s = r.final_state;
  const std::size_t from = static_cast<std::size_t>(p.samples_per_cycle) * p.transient_cycles;
  ASSERT_GE(from, 1u);
  const std::vector<double>& phi = r.series.phi;
  const double ly_end = s.walls.y_top - s.walls.y_bottom;
  const double ly_start = ly_end * phi.back() / phi[from - 1];
  const double window = r.series.time.back() - r.series.time[from - 1];
  const double lhs = mean_of(r.series.pressure_top, from) + mean_of(r.series.pressure_bottom, from) -
                     2 * p.pressure;
  const double drag = s.walls.damping * (ly_end - ly_start) / (r.l0 * window);
  const double inertia = s.walls.mass * 2 * (std::fabs(s.walls.v_top) + std::fabs(s.walls.v_bottom)) /
                         (r.l0 * window);
  EXPECT_NEAR(lhs, drag, inertia + 0.01 * p.pressure)
      << what << ": the walls' mean pressure is not what their drift explains";
  std::printf("  pressure balance: <P+> + <P-> - 2P = %+.4e P, drift drag %+.4e P\n",
              lhs / p.pressure, drag / p.pressure);
}

void check_protocol_run(const ProtocolResult& r, const std::string& what) {
  const ProtocolParams& p = r.params;
  const State& s = r.final_state;
  expect_healthy(s, what);
  for (std::size_t k = 0; k < r.series.time.size(); ++k)
    EXPECT_TRUE(std::isfinite(r.series.phi[k] + r.series.pressure_top[k] +
                              r.series.pressure_bottom[k] + r.series.shear_stress[k] +
                              r.series.kinetic_energy[k]))
        << what << ": sample " << k;
  EXPECT_TRUE(std::isfinite(r.phi0 + r.delta_phi + r.storage_modulus + r.loss_modulus)) << what;
  const Overlaps ov = overlaps_of(s);
  const double bound = overlap_bound(r);
  EXPECT_LT(ov.largest, bound) << what;
  // The walls hold the packing: each ends within 0.01 d0 of it. Not "touching at the end": in
  // the collisional flow at P̂ = 2e-5, γ0 = 1 (δφ ≈ −0.02) a wall row is off the packing now
  // and then between collisions (seed 7 ended 2.9e-4 d0 off after the pair loop's sums were
  // regrouped, touching before; its mean pressure is within 1 %). A lost wall drifts away by
  // diameters.
  EXPECT_LT(ov.bottom_wall_gap, 0.01) << what << ": the bottom wall lost the packing";
  EXPECT_LT(ov.top_wall_gap, 0.01) << what << ": the top wall lost the packing";
  const std::size_t from = static_cast<std::size_t>(p.samples_per_cycle) * p.transient_cycles;
  const double top = mean_of(r.series.pressure_top, from);
  const double bottom = mean_of(r.series.pressure_bottom, from);
  const double tol = pressure_tolerance(p);
  EXPECT_NEAR(top, p.pressure, tol * p.pressure) << what;
  EXPECT_NEAR(bottom, p.pressure, tol * p.pressure) << what;
  std::printf(
      "%s: relax %lld%s phi0 %.5f dphi %+.2e+-%.1e G' %+.4g | overlap %.2e (bound %.2e) | "
      "wall gaps %+.1e %+.1e | "
      "P_w/P top %.5f bottom %.5f | %lld steps %.2f s\n",
      what.c_str(), r.relaxation.steps, r.relaxation.converged ? "" : " (not converged)", r.phi0,
      r.delta_phi, r.delta_phi_err, r.storage_modulus, ov.largest, bound, ov.bottom_wall_gap,
      ov.top_wall_gap, top / p.pressure,
      bottom / p.pressure, r.steps, r.wall_time_s);
  expect_pressure_balance(r, what);
}

// ---- the protocol at reduced size ---------------------------------------------------------

ProtocolParams hard_run(double mu, double pressure, double gamma) {
  ProtocolParams p;
  p.n = 128;
  p.mu = mu;
  p.pressure = pressure;
  p.gamma = gamma;
  p.frequency = 2e-3;                                               // see the top
  if (gamma >= 0.5) p.frequency = pressure >= 2e-3 ? 1e-3 : 1e-4;  // I ≈ 0.15
  if (gamma < 1e-3) p.frequency = 2e-4;                             // quasi-static
  p.transient_cycles = 1;
  p.measured_cycles = 2;
  p.samples_per_cycle = 100;
  p.growth_steps = 2000;
  p.relax_max_steps = 400000;
  p.seed = 7;
  return p;
}

// Runs shared between tests (the small-strain corners are also the linearity test's runs).
const ProtocolResult& run_cached(const ProtocolParams& p) {
  struct Entry {
    ProtocolParams p;
    std::unique_ptr<ProtocolResult> r;
  };
  static std::vector<Entry> cache;
  auto same = [](const ProtocolParams& a, const ProtocolParams& b) {
    return a.n == b.n && a.mu == b.mu && a.pressure == b.pressure && a.gamma == b.gamma &&
           a.frequency == b.frequency && a.dt == b.dt && a.phi_ini == b.phi_ini &&
           a.seed == b.seed && a.transient_cycles == b.transient_cycles &&
           a.measured_cycles == b.measured_cycles && a.samples_per_cycle == b.samples_per_cycle &&
           a.growth_steps == b.growth_steps && a.relax_max_steps == b.relax_max_steps &&
           a.skin == b.skin && a.growth_friction == b.growth_friction &&
           a.relax_friction == b.relax_friction && a.relax_min_steps == b.relax_min_steps;
  };
  for (const Entry& e : cache)
    if (same(e.p, p)) return *e.r;
  cache.push_back({p, std::make_unique<ProtocolResult>(run_protocol(p))});
  return *cache.back().r;
}

struct Corner {
  double mu, pressure, gamma;
};

void PrintTo(const Corner& c, std::ostream* os) {  // names the case in ctest's list
  *os << "mu " << c.mu << " P " << c.pressure << " gamma " << c.gamma;
}

std::string tag(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  std::string s = b;
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

std::string corner_name(const Corner& c) {
  return "mu" + tag(c.mu) + "_P" + tag(c.pressure) + "_gamma" + tag(c.gamma);
}

std::string corner_param_name(const ::testing::TestParamInfo<Corner>& info) {
  return corner_name(info.param);
}

class Corners : public ::testing::TestWithParam<Corner> {};

// The relaxation must converge (RelaxationCriterion) and the run pass the common checks. At
// γ0 = 1e-6 the shear must not compact the packing: |δφ| ≤ 3 σ + 1e-5. The floor 1e-5 is the
// resolution of φ0 itself: the relaxation stops once consecutive 10⁴-step windows agree to 1e-5
// in φ, so a residual creep below that is not a response to the shear (the same δφ appears
// without any shear: see Elastic).
// One run cannot show it: the marginal packing at P̂ = 2e-5 (N = 128, μ = 0) now and then
// rearranges by itself after the relaxation has stopped (δφ 1e-5 … 1.5e-3 in one step of φ),
// and whether such an event falls in a given seed's window changes with round-off. Measured
// over seeds 1–20: with the engine before the pair loop regrouped its force sums, 0 runs of 20
// at skin 0.15 and 5 of 40 at skins 0.12 and 0.18 (the skin changes nothing but the order of
// the sums); after it, 2 of 20 (seeds 7 and 9) and 0 of 40. Otherwise |δφ| ≤ 8e-6. So the
// check takes the median over five seeds.
TEST_P(Corners, FinishHealthyAtTheImposedPressure) {
  const Corner c = GetParam();
  const ProtocolResult& r = run_cached(hard_run(c.mu, c.pressure, c.gamma));
  EXPECT_TRUE(r.relaxation.converged);
  check_protocol_run(r, corner_name(c));
  if (c.gamma <= 1e-6) {
    std::vector<double> excess;  // |δφ| − 3σ per seed
    for (unsigned seed : {7u, 1u, 2u, 3u, 4u}) {
      ProtocolParams p = hard_run(c.mu, c.pressure, c.gamma);
      p.seed = seed;
      const ProtocolResult& rs = run_cached(p);
      std::printf("  seed %u: dphi %+.2e +- %.1e\n", seed, rs.delta_phi, rs.delta_phi_err);
      excess.push_back(std::fabs(rs.delta_phi) - 3 * rs.delta_phi_err);
    }
    std::nth_element(excess.begin(), excess.begin() + 2, excess.end());
    EXPECT_LE(excess[2], RelaxationCriterion{}.phi_change) << "median over five seeds";
  }
}

INSTANTIATE_TEST_SUITE_P(HardCases, Corners,
                         ::testing::Values(Corner{0, 2e-5, 1e-6}, Corner{0, 2e-5, 1},
                                           Corner{0, 2e-3, 1e-6}, Corner{0, 2e-3, 1},
                                           Corner{1, 2e-5, 1e-6}, Corner{1, 2e-5, 1},
                                           Corner{1, 2e-3, 1e-6}, Corner{1, 2e-3, 1}),
                         corner_param_name);

// ---- small strain: elastic and linear ------------------------------------------------------

// Least-squares fit of σ_a − σ_b over the measured cycles, as the protocol fits σ itself
// (moduli.hpp), for the strain amplitude γ_a − γ_b: the response that the extra strain caused.
Moduli fit_difference(const ProtocolResult& a, const ProtocolResult& b, double gamma) {
  const ProtocolParams& p = a.params;
  const std::size_t from = static_cast<std::size_t>(p.samples_per_cycle) * p.transient_cycles;
  const double omega = 2 * std::numbers::pi * p.frequency;
  const double window = a.series.time[1] - a.series.time[0];
  std::vector<double> t, d;
  for (std::size_t k = from; k < a.series.time.size(); ++k) {
    t.push_back(a.series.time[k] - 0.5 * window);
    d.push_back(a.series.shear_stress[k] - b.series.shear_stress[k]);
  }
  return fit_moduli(t, d, omega, gamma, window);
}

class Elastic : public ::testing::TestWithParam<Corner> {};

// γ0 = 1e-6 and 2e-6 from the same relaxed packing (same seed: the relaxation is bit-identical),
// plus γ0 = 0 for what the packing does on its own (residual creep; it projects onto sin Ωt and
// enters the fitted G′ divided by γ0).
//  * G′ fitted by the protocol agrees within 2 % (measured 0.2 % at μ = 0, 0.02 % at μ = 1;
//    over seeds 1–4 ≤ 0.4 %, except a frictionless packing (seed 2) whose G′ is −2e-4, i.e.
//    zero: there the background/γ0 dominates and the ratio means nothing).
//  * The stress the shear causes, σ(γ0) − σ(0), fitted the same way, gives G′ within 1 %
//    (measured 0.15 % and < 1e-4; ≤ 0.5 % over seeds 1–4, seed 2 included): the stress amplitude
//    doubles with γ0. And G″ ≪ G′ (elastic), G′ > 0.
//  * The δφ the shear causes, δφ(γ0) − δφ(0), is zero within 3 σ + 1e-7 (measured 6e-10 with
//    σ = 2e-10 at μ = 1, 1e-10 at μ = 0; over seeds 1–4 up to 3.5e-9 with σ = 2.6e-9). Shifts
//    of 1e-9 are 1e-4 of the φ resolution of the relaxation (1e-5) and σ does not always cover
//    them; the floor is 1 % of that resolution.
// Only P̂ = 2e-3. At P̂ = 2e-5 (measured over seeds 1–7, Ω/2π = 2e-4) the shear-caused G′ of 1e-6
// and 2e-6 differ by up to 20 %: the relaxed packing still moves (kinetic energy 1e-11–1e-10
// per disk; the relaxation criterion does not ask it to stop), the signal G′γ0 ~ 1e-9 is a
// perturbation of a moving trajectory, and the difference of two such runs is not linear in
// γ0 at that level. Not tested there.
TEST_P(Elastic, StressAmplitudeIsProportionalToTheStrain) {
  const Corner c = GetParam();
  const ProtocolResult& r0 = run_cached(hard_run(c.mu, c.pressure, 0.0));
  const ProtocolResult& r1 = run_cached(hard_run(c.mu, c.pressure, 1e-6));
  const ProtocolResult& r2 = run_cached(hard_run(c.mu, c.pressure, 2e-6));
  ASSERT_EQ(r1.phi0, r2.phi0) << "the same seed must give the same relaxed packing";
  const Moduli d1 = fit_difference(r1, r0, 1e-6), d2 = fit_difference(r2, r0, 2e-6);
  std::printf("%s: G' %.6g and %.6g (ratio %.5f); shear-caused G' %.6g and %.6g (ratio %.6f), "
              "G'' %.3g %.3g\n",
              corner_name(c).c_str(), r1.storage_modulus, r2.storage_modulus,
              r2.storage_modulus / r1.storage_modulus, d1.storage, d2.storage,
              d2.storage / d1.storage, d1.loss, d2.loss);
  std::printf("  dphi: gamma 0 %+.3e+-%.1e, 1e-6 %+.3e+-%.1e, 2e-6 %+.3e+-%.1e\n", r0.delta_phi,
              r0.delta_phi_err, r1.delta_phi, r1.delta_phi_err, r2.delta_phi, r2.delta_phi_err);
  EXPECT_GT(r1.storage_modulus, 0.0);
  EXPECT_NEAR(r2.storage_modulus / r1.storage_modulus, 1.0, 0.02);
  EXPECT_GT(d1.storage, 0.0);
  EXPECT_NEAR(d2.storage / d1.storage, 1.0, 0.01);
  EXPECT_LT(std::fabs(d1.loss), 0.2 * d1.storage) << "elastic: G'' small against G'";
  EXPECT_LE(std::fabs(r1.delta_phi - r0.delta_phi), 3 * r1.delta_phi_err + 1e-7);
  EXPECT_LE(std::fabs(r2.delta_phi - r0.delta_phi), 3 * r2.delta_phi_err + 1e-7);
}

INSTANTIATE_TEST_SUITE_P(HardCases, Elastic,
                         ::testing::Values(Corner{0, 2e-3, 1e-6}, Corner{1, 2e-3, 1e-6}),
                         corner_param_name);

// ---- the time step near its bound -----------------------------------------------------------

// Mean kinetic energy per disk over the shear.
double mean_kinetic_energy_per_disk(const ProtocolResult& r) {
  return mean_of(r.series.kinetic_energy) / r.params.n;
}

// A quasi-static run (γ0 = 1e-6, P̂ = 2e-3) at dt = fraction × the bound the engine enforces,
// against the same run at the paper's dt = 0.05. The packing must relax (converged), come to
// nearly the same φ0 (within 0.01: different dt give different packings, measured 2e-3 apart),
// stay cold (kinetic energy per disk below 1e-8, against 1e-11 (μ = 1) and 2e-12 (μ = 0) at
// dt = 0.05 and an elastic energy per contact of ½ P̂² = 2e-6) and its contacts stick (sliding
// fraction below 1 %; 0 at dt = 0.05). The engine may instead refuse the dt (InvalidParameter)
// or stop the run (UnstableRun): either is a correct answer; wrong numbers returned as results
// are not.
void check_time_step(double mu, double fraction, double limit) {
  const ProtocolResult& ref = run_cached(hard_run(mu, 2e-3, 1e-6));
  ProtocolParams p = hard_run(mu, 2e-3, 1e-6);
  p.dt = fraction * limit;
  // Same physical durations: cycles are set by the frequency; growth by its steps.
  p.growth_steps = static_cast<long long>(std::llround(p.growth_steps * 0.05 / p.dt));
  const std::string what = "mu " + tag(mu) + " dt " + tag(p.dt) + " (" + tag(fraction) +
                           " x limit " + tag(limit) + ")";
  std::unique_ptr<ProtocolResult> r;
  try {
    r = std::make_unique<ProtocolResult>(run_protocol(p));
  } catch (const InvalidParameter& e) {
    std::printf("%s: refused (%s)\n", what.c_str(), e.what());
    EXPECT_EQ(e.field(), "dt");
    return;
  } catch (const UnstableRun& e) {
    std::printf("%s: stopped (%s)\n", what.c_str(), e.what());
    return;
  }
  const double ke = mean_kinetic_energy_per_disk(*r), ke_ref = mean_kinetic_energy_per_disk(ref);
  const double sliding = mean_of(r->series.sliding_fraction);
  std::printf("%s: phi0 %.5f (dt 0.05: %.5f), KE/disk %.2e (dt 0.05: %.2e), sliding %.3f\n",
              what.c_str(), r->phi0, ref.phi0, ke, ke_ref, sliding);
  EXPECT_TRUE(r->relaxation.converged) << what;
  EXPECT_NEAR(r->phi0, ref.phi0, 0.01) << what;
  EXPECT_LT(ke, 1e-8) << what << ": the packing heats itself";
  EXPECT_LT(sliding, 0.01) << what;
  check_protocol_run(*r, what);
}

// Just below the bound validate() enforces for protocol runs (packing_dt_limit: 0.054 with
// friction, 0.107 without), below the heating onsets described next: like dt = 0.05.
TEST(HardCases, TimeStepJustBelowTheValidatedBound) {
  check_time_step(1.0, 0.99, packing_dt_limit(ContactParams{}, 0.7, true));
  check_time_step(0.0, 0.99, packing_dt_limit(ContactParams{}, 0.7, false));
}

// Found by this test and fixed: dt = 0.9 × the pair bound (0.119 with friction, 0.232
// without), which validate() used to accept, returned numbers from a packing that heats
// itself; validate() now holds protocol runs to packing_dt_limit and refuses it (field "dt"). The bound of
// stability.hpp is for one contact; a disk with z contacts has z times the stiffness and the
// damping, and the damping's extrapolated velocity u makes a purely dissipative mode stable only
// for (damping rate) × dt < 1: for a 0.7 disk (m = 0.49) with four contacts, 4 ξ/m × dt < 1,
// dt < 0.12 — where the frictionless heating starts. None of the health checks (NaN, overlap,
// the kinetic-energy bound of check_kinetic_energy) notices a packing that boils at bounded
// energy: its disks move ~1e-3 per step, far below half the skin; only validate() can refuse it.
// Measured (N = 128, seed 7, P̂ = 2e-3, γ0 = 1e-6, growth over the same physical time):
//   μ = 1, dt = 0.107: relaxation not converged after 4e5 steps, φ0 = 0.708 (0.820 at
//     dt = 0.05), kinetic energy per disk 1.7e-4 (1.3e-11), 28 % of contacts sliding (0).
//     At P̂ = 2e-5 (growth 2000 steps): φ0 = 0.607, and the walls lose the packing (their mean
//     pressure 0.01 P̂ at γ0 = 1e-6).
//   μ = 1 onset between dt = 0.07 and 0.08 (0.59–0.67 × the bound): at 0.08 the kinetic energy
//     per disk is 5e-9 (50× that at 0.05) and 8 % of contacts slide; at 0.09 φ0 = 0.792 and the
//     relaxation no longer converges. N = 400 the same (0.08: no convergence in 4e5 steps;
//     0.107: φ0 = 0.710 against 0.814).
//   μ = 0, dt = 0.208: relaxation not converged, kinetic energy per disk 4.4e-5 (2e-12).
//     Onset between dt = 0.110 (7e-13) and 0.116 (8e-7 to 8e-6), 0.47–0.5 × the bound.
// Either validate() should refuse such dt (a bound for a packing, not for a pair) or the run
// should stop with UnstableRun (the energy check issue 6 asks for). Both pass this test.
TEST(HardCases, TimeStepNearThePairBoundIsRefused) {
  check_time_step(1.0, 0.9, stable_dt_limit(ContactParams{}, 0.7, true));
  check_time_step(0.0, 0.9, stable_dt_limit(ContactParams{}, 0.7, false));
}

// ---- the overdamped smallest pair -----------------------------------------------------------

// Two 0.7 d0 disks head-on: m_eff = 0.245, ξn = 1 > 2 sqrt(kn m_eff) = 0.99, overdamped. The
// exact solution from first touch at relative speed v0: δ(t) = v0 (e^{−λ1 t} − e^{−λ2 t})/(λ2 −
// λ1), λ = β ∓ sqrt(β² − ω0²), β = ξn/(2 m_eff), ω0² = kn/m_eff; δ rises once to its peak and
// then decays to 0 without crossing it: no overshoot, restitution 0 (the disks end at rest
// relative to each other, just touching). Checked step by step: momentum exactly conserved,
// after the peak δ never rises again and the pair never re-touches once apart, the relative
// speed left is below 1e-3 v0, the peak within 2.5 dt (relative) of the exact one (the peak,
// 0.5 time units wide, is sampled every dt; 8 entry phases within a step).
struct PairRun {
  double peak = 0, restitution = 0;
  int rises_after_peak = 0, retouches = 0;
  double momentum = 0;
};

PairRun overdamped_pair(double dt, double speed, double gap) {
  Scene sc = testing::head_on_pair(0.7, dt, gap, speed);
  SceneSetup s = prepare_scene(sc);
  const auto& p = s.state.particles;
  PairRun out;
  double prev = -1;
  bool touched = false, apart = false;
  int peak_step = -1;
  const int steps = static_cast<int>(20 / dt);
  for (int k = 0; k < steps; ++k) {
    testing::step_once(s);
    EXPECT_TRUE(std::isfinite(p.x[0] + p.x[1] + p.vx[0] + p.vx[1] + p.force[0].fx()));
    out.momentum = std::max(out.momentum, std::fabs(p.vx[0] + p.vx[1]) * 0.49);
    const double delta = 0.7 - std::fabs(p.x[1] - p.x[0]);
    if (delta > 0) {
      if (apart) ++out.retouches;
      touched = true;
      if (delta > out.peak) {
        out.peak = delta;
        peak_step = k;
      } else if (peak_step >= 0 && delta > prev) {
        ++out.rises_after_peak;
      }
    } else if (touched) {
      apart = true;
    }
    prev = delta;
  }
  out.restitution = (p.vx[1] - p.vx[0]) / (2 * speed);
  return out;
}

double exact_overdamped_peak(double v0) {
  const double m_eff = 0.245, beta = 1 / (2 * m_eff), w2 = 1 / m_eff;
  const double root = std::sqrt(beta * beta - w2), l1 = beta - root, l2 = beta + root;
  const double t = std::log(l2 / l1) / (l2 - l1);
  return v0 * (std::exp(-l1 * t) - std::exp(-l2 * t)) / (l2 - l1);
}

void check_overdamped_pair(double dt) {
  for (double speed : {0.05, 0.2})  // relative speeds 0.1 and 0.4: peaks 2.6 % and 10 % of d
  for (int phase = 0; phase < 8; ++phase) {  // the first touch at 8 points within a step
    const PairRun r = overdamped_pair(dt, speed, 0.1 + phase * 2 * speed * dt / 8);
    const double exact = exact_overdamped_peak(2 * speed);
    std::printf("dt %.4g, v0 %.2g: peak %.4e (exact %.4e), rises after peak %d, retouches %d, "
                "restitution %.2e, |momentum| %.1e\n",
                dt, 2 * speed, r.peak, exact, r.rises_after_peak, r.retouches, r.restitution,
                r.momentum);
    EXPECT_LE(r.momentum, 1e-15);
    EXPECT_EQ(r.rises_after_peak, 0) << "dt " << dt << ": the overdamped contact rings";
    EXPECT_EQ(r.retouches, 0) << "dt " << dt;
    EXPECT_GE(r.restitution, -1e-12) << "dt " << dt << ": the disks must not pass through";
    EXPECT_LT(r.restitution, 1e-3) << "dt " << dt << ": an overdamped pair must not bounce";
    // Sampled every dt, the peak's error grows with dt: measured over the 8 entry phases
    // −8/+10 % at dt = 0.05, −22/+18 % at 0.1, −29/+20 % at 0.139, −35/+24 % at 0.16.
    EXPECT_NEAR(r.peak, exact, 2.5 * dt * exact) << "dt " << dt;
  }
}

TEST(HardCases, OverdampedSmallestPairDoesNotOvershoot) {
  const double limit = stable_dt_limit(ContactParams{}, 0.7, false);  // 0.232, normal mode
  for (double dt : {0.05, 0.1, 0.6 * limit}) check_overdamped_pair(dt);
}

// Near its stability bound the scheme's overdamped eigenvalue turns negative, so the pair
// rings instead of creeping: at dt = 0.9 × 0.232 = 0.208 δ rose again after its peak (by up to
// 23 % of it over 16 entry phases) and the disks parted with restitution up to 0.02 instead of
// 0; the first rise appears at 0.74 × the bound (0.7 % of the peak), none up to 0.72 ×. Found
// by this test; explicit scenes are now held to kSceneSafety = 0.7 of the pair bound
// (stability.hpp): such a dt is refused naming "dt", and just below the bound the pair
// creeps as it should, at every entry phase.
TEST(HardCases, OverdampedSmallestPairNearTheStabilityLimit) {
  const double pair = stable_dt_limit(ContactParams{}, 0.7, false);
  for (double f : {0.9, 0.74, kSceneSafety})
    EXPECT_EQ(field_of([&] { prepare_scene(testing::head_on_pair(0.7, f * pair)); }), "dt") << f;
  check_overdamped_pair(0.99 * scene_dt_limit(ContactParams{}, 0.7, false));
}

// ---- walls started far from the packing ------------------------------------------------------

// A relaxed packing (μ = 1) with its walls moved `gap` d0 outward each and everything at rest,
// as an explicit scene. Under P the walls must come in at about their terminal speed
// v = P̂ L0/ξ_d (reached after m_w/ξ_d = 9 time units), meet the packing within twice the time
// gap/v (measured 1.2× at P̂ = 2e-3, 1.03× at 2e-5, read every 1/50 of the run), and settle:
// both walls touching, the mean pressure over the last fifth within 1 % of P̂ (the walls are
// then at rest; measured 1e-5), a jammed packing (φ in [0.78, 0.87], as for φ0: the released
// packing expands while the walls travel and is recompressed, so it need not come back to φ0;
// measured φ − φ0 = −9e-4 at P̂ = 2e-3, +9e-4 at 2e-5, +1.1e-2 from another packing),
// overlaps below 20 P̂, and the usual checks.
void check_walls_from_afar(double pressure, double gap, long long steps) {
  ProtocolParams p = hard_run(1.0, pressure, 0.0);
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  p.samples_per_cycle = 10;
  const ProtocolResult& r = run_cached(p);
  const State& s0 = r.final_state;
  Scene sc;
  sc.lx = r.l0;
  sc.contact.mu = 1.0;
  sc.dt = 0.05;
  sc.steps = steps;
  sc.sample_every = steps / 50;
  for (std::size_t i = 0; i < s0.n_bulk; ++i) {
    DiskSpec d;
    d.x = s0.particles.x[i] - sc.lx * std::floor(s0.particles.x[i] / sc.lx);
    d.y = s0.particles.y[i];
    d.diameter = 2 * s0.particles.radius[i];
    sc.particles.push_back(d);
  }
  WallsSpec w;
  w.diameter = 1.0;
  w.y_bottom = s0.walls.y_bottom - gap;
  w.y_top = s0.walls.y_top + gap;
  w.pressure = pressure;
  sc.walls = w;
  const SceneResult res = run_scene(sc);
  const State& s = res.final.state;
  const std::string what = "walls " + tag(gap) + " d0 away, P " + tag(pressure);
  expect_healthy(s, what);
  const Overlaps ov = overlaps_of(s);
  EXPECT_LT(ov.largest, 20 * pressure) << what;
  EXPECT_GT(ov.bottom_wall_contacts, 0) << what;
  EXPECT_GT(ov.top_wall_contacts, 0) << what;
  const std::size_t from = res.samples.size() * 4 / 5;
  double top = 0, bottom = 0;
  for (std::size_t k = from; k < res.samples.size(); ++k) {
    top += res.samples[k].pressure_top;
    bottom += res.samples[k].pressure_bottom;
  }
  top /= static_cast<double>(res.samples.size() - from);
  bottom /= static_cast<double>(res.samples.size() - from);
  // Reached the packing: the first sample with both walls pushed by it.
  long long reached = -1;
  for (const SceneSample& m : res.samples)
    if (reached < 0 && m.pressure_top > 0.5 * pressure && m.pressure_bottom > 0.5 * pressure)
      reached = m.step;
  const double phi = area_fraction(s);
  std::printf("%s: walls reach the packing by step %lld; final phi %.5f (phi0 %.5f), P_w/P "
              "%.5f %.5f over the last fifth, overlap %.2e, %.2f s\n",
              what.c_str(), reached, phi, r.phi0, top / pressure, bottom / pressure, ov.largest,
              res.wall_time_s);
  const double travel_steps = gap / (pressure * sc.lx / w.damping) / sc.dt;
  std::printf("  arrival after %.2f x the travel time at terminal speed\n", reached / travel_steps);
  EXPECT_GT(reached, 0) << what;
  EXPECT_LT(reached, 2 * travel_steps) << what;
  EXPECT_NEAR(top, pressure, 0.01 * pressure) << what;
  EXPECT_NEAR(bottom, pressure, 0.01 * pressure) << what;
  EXPECT_GT(phi, 0.78) << what;
  EXPECT_LT(phi, 0.87) << what;
}

TEST(HardCases, WallsStartedFarFromThePackingComeInAndHoldThePressure) {
  check_walls_from_afar(2e-3, 3.0, 40000);
  check_walls_from_afar(2e-5, 2.0, 600000);  // terminal speed 1.8e-4: 2.2e5 steps to arrive
}

// ---- a denser start and μ > 1 --------------------------------------------------------------

// Growth to φ_ini = 0.9, far above jamming (overlaps of several % before the walls are let go,
// so they fly outward first). Quasi-static at P̂ = 2e-5, sheared at P̂ = 2e-3.
TEST(HardCases, DenseStart) {
  for (double mu : {0.0, 1.0}) {
    for (auto [pressure, gamma] : {std::pair{2e-5, 1e-6}, std::pair{2e-3, 0.1}}) {
      ProtocolParams p = hard_run(mu, pressure, gamma);
      p.phi_ini = 0.9;
      // The walls fly outward first and come back at terminal speed: at P̂ = 2e-5, μ = 0 the
      // relaxation took 270k–390k steps over seeds 1–7 (dilatancy-run --phi_ini 0.9 --n 128 …),
      // so hard_run's 400k cap had no margin (a sanitizer build's rounding needed more).
      p.relax_max_steps = 800000;
      const ProtocolResult& r = run_cached(p);
      EXPECT_TRUE(r.relaxation.converged);
      EXPECT_GT(r.phi0, 0.76);
      EXPECT_LT(r.phi0, 0.87);
      check_protocol_run(r, "phi_ini 0.9, mu " + tag(mu) + ", P " + tag(pressure) + ", gamma " +
                                tag(gamma));
    }
  }
}

// μ = 5: the Coulomb limit is almost never reached; every contact is a stiff sticking spring.
TEST(HardCases, FrictionFive) {
  for (auto [pressure, gamma] :
       {std::pair{2e-5, 1e-6}, std::pair{2e-3, 1e-6}, std::pair{2e-3, 0.1}, std::pair{2e-3, 1.0}}) {
    const ProtocolResult& r = run_cached(hard_run(5.0, pressure, gamma));
    EXPECT_TRUE(r.relaxation.converged);
    check_protocol_run(r, "mu 5, P " + tag(pressure) + ", gamma " + tag(gamma));
  }
}

// ---- the engine reports a blow-up --------------------------------------------------------------

// Frictionless, dt = 0.97 × the pair bound — past what prepare_scene accepts (kSceneSafety),
// set on the prepared state, as a bug or an unforeseen case would: a dense periodic packing
// blows up, and the engine must stop with UnstableRun naming the step rather than return
// numbers. `max_overlap` 0.25 is the default bound; 1e9 takes the overlap check out, leaving
// the energy check (check_kinetic_energy) alone to catch it, long before a number turns
// non-finite. Returns the message.
std::string blow_up(double max_overlap, long long* step_reported, long long* steps_run) {
  Scene sc = testing::periodic_packing(256, 0.86, 0.05, 0.0, 3);
  sc.dt = 0.05;
  SceneSetup s = prepare_scene(sc);
  s.settings.dt = 0.97 * stable_dt_limit(ContactParams{}, 0.7, false);
  s.settings.max_overlap = max_overlap;
  long long done = 0;
  try {
    for (; done < 20000; done += 100) {
      StepSums sums;
      ContactObservation obs;
      advance(s.state, s.effects, s.settings, 100, sums, &obs);
    }
  } catch (const UnstableRun& e) {
    *step_reported = e.step();
    *steps_run = done + 100;
    std::printf("dt %.4f, max_overlap %g: %s\n", s.settings.dt, max_overlap, e.what());
    return e.what();
  }
  return "";
}

TEST(HardCases, BlowUpIsReportedAsUnstable) {
  long long step = -1, run = -1;
  const std::string what = blow_up(0.25, &step, &run);
  ASSERT_FALSE(what.empty()) << "dt 0.97 x the pair bound should have blown up";
  EXPECT_EQ(what.rfind("unstable: ", 0), 0u) << what;
  EXPECT_EQ(step, run) << "the step named is the step the check ran at";
}

TEST(HardCases, EnergyBlowUpIsCaughtWithoutTheOverlapBound) {
  long long step = -1, run = -1;
  const std::string what = blow_up(1e9, &step, &run);
  ASSERT_FALSE(what.empty()) << "dt 0.97 x the pair bound should have blown up";
  EXPECT_NE(what.find("energy blow-up"), std::string::npos) << what;
  EXPECT_EQ(step, run);
}

// The bound itself, on one free disk (no neighbour: nothing else can fire): a disk that moves
// 0.98 × half the skin per step runs on; 1.02 × is stopped at the first check.
TEST(HardCases, EnergyBoundIsHalfTheSkinPerStep) {
  for (double factor : {0.98, 1.02}) {
    Scene sc;
    sc.lx = sc.ly = 20;
    sc.dt = 0.05;
    sc.particles.push_back({.x = 1, .y = 1, .vx = factor * 0.5 * sc.skin / sc.dt, .diameter = 1});
    SceneSetup s = prepare_scene(sc);
    StepSums sums;
    if (factor < 1) {
      EXPECT_NO_THROW(advance(s.state, s.effects, s.settings, 10, sums));
    } else {
      try {
        advance(s.state, s.effects, s.settings, 10, sums);
        ADD_FAILURE() << "a disk moving " << factor << " x half the skin per step was not stopped";
      } catch (const UnstableRun& e) {
        EXPECT_NE(std::string(e.what()).find("kinetic energy"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("disk 0"), std::string::npos) << e.what();
        EXPECT_EQ(e.step(), 10);
      }
    }
  }
}

// ---- a long run: no drift --------------------------------------------------------------------

// N = 64 (L0 = 7), μ = 1, P̂ = 2e-3, 10⁶ steps after a short protocol run, read every 10⁴ steps.
//  * At rest (γ0 = 0): nothing may change. φ constant to 1e-6 (measured spread 2e-7); bulk
//    momentum below 1e-3 (M × 2e-5, the speed of a disk carrying the ~1e-10 of kinetic energy
//    left by the relaxation; measured ≤ 1.1e-4) and no larger in the second half than in the
//    first (measured 3e-6 against 1.1e-4); kinetic energy per disk below 1e-9 and not growing
//    (measured: 1.4e-10 decaying to 5e-13); each window's wall pressure within 1e-4 of P̂
//    (measured 7e-6).
//  * Sheared (γ0 = 0.01, Ω/2π = 7e-4, 28 cycles; 28571 steps per cycle, so the readings fall
//    on every phase): bulk momentum below 4 M A Ω, M the bulk mass (a packing carried along by
//    one wall would reach M A Ω; slips at γ0 = 0.01 move it faster for a moment: measured
//    1.06 M A Ω, 1.75 at Ω/2π = 1e-3) and below 0.25 M A Ω on average over the run (no net drag;
//    measured 0.04); kinetic energy per disk below 1e-6 (measured ≤ 7.6e-8) and the second
//    half's largest below 5× the first half's (measured 0.2×); φ over the last quarter within
//    2e-3 of the third quarter (measured 7.6e-4; shear itself compacts the packing, by ~1e-3
//    over the run); every window's pressure within 0.5 % of P̂ (measured 0.15 %).
// About 1.3 s each on one core.
struct LongRun {
  std::vector<double> phi, px, py, ke, pt, pb;
  double mass = 0, wall_speed = 0;
};

LongRun long_run(double gamma) {
  ProtocolParams p;
  p.n = 64;
  p.mu = 1.0;
  p.pressure = 2e-3;
  p.gamma = gamma;
  p.frequency = 7e-4;  // 28571 steps per cycle: the 10⁴-step readings fall on every phase
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  p.samples_per_cycle = 10;
  p.growth_steps = 2000;
  p.seed = 7;
  ProtocolResult r = run_protocol(p);
  State s = std::move(r.final_state);
  LongRun out;
  for (std::size_t i = 0; i < s.n_bulk; ++i) out.mass += 1 / s.particles.inv_mass[i];
  out.wall_speed = gamma * r.l0 / 2 * 2 * std::numbers::pi * p.frequency;
  for (int c = 0; c < 100; ++c) {
    StepSums sums;
    ContactObservation obs;
    advance(s, r.shear_effects, r.final_settings, 10000, sums, &obs);
    out.phi.push_back(area_fraction(s));
    out.px.push_back(bulk_momentum_x(s));
    out.py.push_back(bulk_momentum_y(s));
    out.ke.push_back(kinetic_energy(s) / p.n);
    out.pt.push_back(sums.pressure_top / sums.steps);
    out.pb.push_back(sums.pressure_bottom / sums.steps);
  }
  expect_healthy(s, "long run, gamma " + tag(gamma));
  return out;
}

double max_abs(const std::vector<double>& v, std::size_t from = 0, std::size_t to = SIZE_MAX) {
  double m = 0;
  for (std::size_t k = from; k < std::min(to, v.size()); ++k) m = std::max(m, std::fabs(v[k]));
  return m;
}

TEST(HardCases, LongRunAtRestDoesNotDrift) {
  const LongRun l = long_run(0.0);
  const double p = 2e-3;
  const double phi_spread = *std::max_element(l.phi.begin(), l.phi.end()) -
                            *std::min_element(l.phi.begin(), l.phi.end());
  double worst_pressure = 0;
  for (std::size_t k = 0; k < l.pt.size(); ++k)
    worst_pressure = std::max({worst_pressure, std::fabs(l.pt[k] - p), std::fabs(l.pb[k] - p)});
  std::printf("at rest, 1e6 steps: phi spread %.2e, |p_bulk| <= %.2e, %.2e, KE/disk first half "
              "<= %.2e, second <= %.2e, |P_w - P| <= %.2e P\n",
              phi_spread, max_abs(l.px), max_abs(l.py), max_abs(l.ke, 0, 50), max_abs(l.ke, 50),
              worst_pressure / p);
  EXPECT_LT(phi_spread, 1e-6);
  EXPECT_LT(max_abs(l.px), 1e-3);
  EXPECT_LT(max_abs(l.py), 1e-3);
  EXPECT_LE(std::max(max_abs(l.px, 50), max_abs(l.py, 50)),
            std::max(max_abs(l.px, 0, 50), max_abs(l.py, 0, 50)));
  EXPECT_LT(max_abs(l.ke), 1e-9);
  EXPECT_LE(max_abs(l.ke, 50), max_abs(l.ke, 0, 50));
  EXPECT_LT(worst_pressure, 1e-4 * p);
}

TEST(HardCases, LongShearedRunDoesNotDrift) {
  const LongRun l = long_run(0.01);
  const double p = 2e-3;
  const double bound = 4 * l.mass * l.wall_speed;
  const double third = mean_of(l.phi, 50, 75), fourth = mean_of(l.phi, 75);
  double worst_pressure = 0;
  for (std::size_t k = 0; k < l.pt.size(); ++k)
    worst_pressure = std::max({worst_pressure, std::fabs(l.pt[k] - p), std::fabs(l.pb[k] - p)});
  std::printf("sheared, 1e6 steps: |p_bulk| <= %.2e, %.2e (M A Omega %.2e), KE/disk first half "
              "<= %.2e, second <= %.2e, phi quarters %.5f %.5f %.5f %.5f, |P_w - P| <= %.2e P\n",
              max_abs(l.px), max_abs(l.py), l.mass * l.wall_speed, max_abs(l.ke, 0, 50),
              max_abs(l.ke, 50), mean_of(l.phi, 0, 25), mean_of(l.phi, 25, 50), third, fourth,
              worst_pressure / p);
  EXPECT_LT(max_abs(l.px), bound);
  EXPECT_LT(max_abs(l.py), bound);
  std::printf("  mean p_bulk %+.2e %+.2e\n", mean_of(l.px), mean_of(l.py));
  EXPECT_LT(std::fabs(mean_of(l.px)), 0.25 * l.mass * l.wall_speed);
  EXPECT_LT(std::fabs(mean_of(l.py)), 0.25 * l.mass * l.wall_speed);
  EXPECT_LT(max_abs(l.ke), 1e-6);
  EXPECT_LT(max_abs(l.ke, 50), 5 * max_abs(l.ke, 0, 50));
  EXPECT_NEAR(fourth, third, 2e-3);
  EXPECT_LT(worst_pressure, 5e-3 * p);
}

}  // namespace
}  // namespace dilatancy
