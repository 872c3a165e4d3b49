// Two-disk head-on collisions, μ = 0, against the analytic linear spring-dashpot:
// e = exp(−πβ/ω), t_c = π/ω with β = ξn/(2 m_eff), ω = sqrt(kn/m_eff − β²).
//
// On a lattice of time steps the result depends on where within a step the disks first
// touch (the entry phase): the contact ends on a step boundary, and one step more or less of
// the attractive end of the force changes e by ~Δt ξn/m_eff. So each measurement is repeated
// over 16 entry phases; the worst case and the mean over phases are what is asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dilatancy/laws/normal_linear_dashpot.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

constexpr double kSpeed = 0.05;  // of each disk; relative speed 0.1
constexpr int kPhases = 16;

struct Collision {
  double restitution = 0;
  double duration = 0;
};

double closing_velocity(const State& s) { return s.particles.vx[0] - s.particles.vx[1]; }

// Runs until the pair has touched and separated again; e = −v_after/v_before.
// extrapolate: the dashpots see u = v + (Δt/2) a (the default) or the stored v (stepper.hpp).
Collision collide(double diameter, double dt, double phase, bool extrapolate = true) {
  const double gap = 0.1 + phase * 2 * kSpeed * dt;
  SceneSetup s = prepare_scene(testing::head_on_pair(diameter, dt, gap, kSpeed));
  s.settings.extrapolate_velocity = extrapolate;
  const double v_before = closing_velocity(s.state);
  long long in_contact = 0;
  bool touched = false;
  for (long long step = 0; step < 100000000; ++step) {
    const ContactObservation obs = testing::step_once(s);
    if (obs.contacts > 0) {
      touched = true;
      ++in_contact;
    } else if (touched) {
      break;
    }
  }
  EXPECT_TRUE(touched);
  return {-closing_velocity(s.state) / v_before, in_contact * dt};
}

struct Analytic {
  double restitution, duration;
};

// The law's own closed form (NormalLinearDashpot::restitution, ::contact_time).
Analytic analytic(double diameter) {
  const double m = diameter * diameter, m_eff = m / 2;
  const ContactParams c;  // kn = ξn = 1, the paper's
  return {NormalLinearDashpot::restitution(c, m_eff), NormalLinearDashpot::contact_time(c, m_eff)};
}

struct PhaseStats {
  double worst_error = 0;   // max over phases of |e − e_analytic| / e_analytic
  double mean_error = 0;    // (mean over phases of e) / e_analytic − 1
  double worst_duration_error = 0;  // max |t_c − π/ω|
};

PhaseStats over_phases(double diameter, double dt, bool extrapolate = true) {
  const Analytic a = analytic(diameter);
  PhaseStats st;
  double sum = 0;
  for (int k = 0; k < kPhases; ++k) {
    const Collision c = collide(diameter, dt, (k + 0.37) / kPhases, extrapolate);
    sum += c.restitution;
    st.worst_error = std::max(st.worst_error, std::fabs(c.restitution / a.restitution - 1));
    st.worst_duration_error = std::max(st.worst_duration_error, std::fabs(c.duration - a.duration));
  }
  st.mean_error = sum / kPhases / a.restitution - 1;
  return st;
}

TEST(Collision, AnalyticValuesMatchTheReferenceTable) {
  EXPECT_NEAR(analytic(1.0).restitution, 0.0432, 0.0001);
  EXPECT_NEAR(analytic(0.8).restitution, 0.0026, 0.0001);
  EXPECT_NEAR(analytic(1.0).duration, 3.14, 0.01);
  EXPECT_NEAR(analytic(0.8).duration, 3.80, 0.01);
}

class RestitutionTest : public ::testing::TestWithParam<double> {};

TEST_P(RestitutionTest, WithinOnePercentAtSmallStep) {
  const double d = GetParam();
  const PhaseStats st = over_phases(d, 0.001);
  std::printf("d = %.1f, dt = 0.001: worst |e/e_analytic - 1| = %.3f %%, mean %+.3f %%\n", d,
              100 * st.worst_error, 100 * st.mean_error);
  EXPECT_LT(st.worst_error, 0.01);
  EXPECT_LT(st.worst_duration_error, 0.001 + 0.01 * analytic(d).duration);
}

TEST_P(RestitutionTest, ConvergesAsTheStepShrinks) {
  const double d = GetParam();
  double previous = 1e300;
  for (double dt : {0.05, 0.02, 0.01, 0.005, 0.002, 0.001}) {
    const PhaseStats st = over_phases(d, dt);
    std::printf("d = %.1f, dt = %-6g worst %7.3f %%  mean %+7.3f %%  worst |t_c error| %.4f\n", d,
                dt, 100 * st.worst_error, 100 * st.mean_error, st.worst_duration_error);
    EXPECT_LT(st.worst_error, previous) << "dt = " << dt;
    EXPECT_LE(st.worst_duration_error, dt + 1e-9) << "contact duration off by more than a step";
    previous = st.worst_error;
  }
}

TEST_P(RestitutionTest, WithinTenPercentAtThePaperStep) {
  const double d = GetParam();
  const PhaseStats st = over_phases(d, 0.05);
  std::printf("d = %.1f, dt = 0.05: mean over entry phases %+.2f %%, worst %.2f %%\n", d,
              100 * st.mean_error, 100 * st.worst_error);
  EXPECT_LT(std::fabs(st.mean_error), 0.10);
  // Worst phase: one step of the contact's attractive end, Δt ξn / m_eff, bounds the spread.
  const double m_eff = d * d / 2;
  EXPECT_LT(st.worst_error, 0.05 / m_eff + 0.05);
}

// The plain symplectic Euler step (the dashpots see the stored v; ProtocolParams::
// damping_velocity = 1, the paper's "symplectic Euler method" read literally) converges to the
// same closed form, but at the paper's Δt its dissipation is first order in Δt: its restitution
// is far further off than the default's.
TEST_P(RestitutionTest, PlainSymplecticEulerConvergesButIsFarOffAtThePaperStep) {
  const double d = GetParam();
  const PhaseStats small = over_phases(d, 0.001, false), mid = over_phases(d, 0.01, false);
  const PhaseStats plain = over_phases(d, 0.05, false), extrapolated = over_phases(d, 0.05, true);
  std::printf("d = %.1f: stored v: mean error dt = 0.05 %+.2f %%, 0.01 %+.2f %%, 0.001 %+.3f %%; "
              "u = v + (dt/2) a at 0.05: %+.2f %%\n",
              d, 100 * plain.mean_error, 100 * mid.mean_error, 100 * small.mean_error, 100 * extrapolated.mean_error);
  // First order: the error shrinks with the step, to a few per cent at 0.001 for the stiffly
  // damped 0.8 pair (Δt ξn / m_eff = 0.003 a step).
  EXPECT_LT(std::fabs(small.mean_error), std::fabs(mid.mean_error));
  EXPECT_LT(std::fabs(mid.mean_error), std::fabs(plain.mean_error));
  EXPECT_LT(std::fabs(small.mean_error), 0.03);
  EXPECT_GT(std::fabs(plain.mean_error), 3 * std::fabs(extrapolated.mean_error));
}

INSTANTIATE_TEST_SUITE_P(Pairs, RestitutionTest, ::testing::Values(1.0, 0.8));

TEST(Collision, OverdampedSmallestPairStaysFiniteAndSettles) {
  // 0.7–0.7: β/ω0 = 1.01, no rebound. The overlap decays to zero without oscillating.
  SceneSetup s = prepare_scene(testing::head_on_pair(0.7, 0.05));
  double max_overlap = 0;
  for (int step = 0; step < 20000; ++step) {
    const ContactObservation obs = testing::step_once(s);
    max_overlap = std::max(max_overlap, obs.max_overlap);
    ASSERT_TRUE(std::isfinite(s.state.particles.x[0] + s.state.particles.vx[0]));
  }
  EXPECT_GT(max_overlap, 0.0);
  EXPECT_LT(max_overlap, 0.1);
  const double closing = closing_velocity(s.state);
  EXPECT_LT(std::fabs(closing), 1e-6 * 2 * kSpeed) << "the pair still moves";
  EXPECT_GE(closing, -1e-12) << "an overdamped pair must not rebound";
}

}  // namespace
}  // namespace dilatancy
