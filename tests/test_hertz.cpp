// The Hertz–Mindlin laws (issue 30; laws/normal_hertz_material.hpp, laws/tangential_mindlin.hpp)
// against closed forms and an independent integration: the undamped head-on collision's
// largest overlap and contact time (Johnson 1985, sec. 11.1: ½ m* v² = (2/5) k sqrt(R*) δ_max^{5/2},
// t_c = (4/5) B(2/5, 1/2) δ_max / v), its energy kept (e = 1); the damped one's restitution and
// contact time against a Runge–Kutta integration of m* δ'' = −k a δ − η_n0 m* a δ' written here;
// the law's force, energy and Mindlin's stiffness by hand; and the stepper's Contact through the
// one list.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "dilatancy/dump.hpp"
#include "dilatancy/laws/laws.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/stability.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

constexpr double kSpeed = 0.05;  // of each disk; closing speed 0.1

ContactParams hertz_contact(double damping, double mu = 0.0) {
  ContactParams c;
  c.normal_law = NormalLaw::hertz_material;
  c.tangential_law = TangentialLaw::mindlin;
  c.mu = mu;
  c.hertz.youngs_modulus = 50;
  c.hertz.poisson_ratio = 0.3;
  c.hertz.damping = damping;
  return c;
}

struct Collision {
  double restitution = 0, duration = 0, max_overlap = 0;  // max_overlap: δ, not δ/d
};

// A head-on pair of diameter d under the Hertz law, run until it has touched and parted.
Collision collide(double diameter, double dt, double damping, double phase) {
  const double gap = 0.05 + phase * 2 * kSpeed * dt;
  SceneSetup s = prepare_scene(testing::head_on_pair(diameter, dt, gap, kSpeed));
  s.settings.contact = hertz_contact(damping);
  s.effects = minimal_effects(s.settings.contact, s.settings.drive, false, false);
  EXPECT_EQ(s.effects.normal, NormalLaw::hertz_material);
  const double v_before = s.state.particles.vx[0] - s.state.particles.vx[1];
  Collision c;
  long long in_contact = 0;
  bool touched = false;
  for (long long step = 0; step < 10000000; ++step) {
    const ContactObservation obs = testing::step_once(s);
    if (obs.contacts > 0) {
      touched = true;
      ++in_contact;
      c.max_overlap = std::max(c.max_overlap, obs.max_overlap * diameter);  // obs: δ / (r_a + r_b)
    } else if (touched) {
      break;
    }
  }
  EXPECT_TRUE(touched);
  c.restitution = -(s.state.particles.vx[0] - s.state.particles.vx[1]) / v_before;
  c.duration = in_contact * dt;
  return c;
}

// The 1D collision m* δ'' = −k a δ − η m* a δ' (a = sqrt(R* δ)) by classical RK4 at a tiny step,
// from δ = 0, δ' = v to δ = 0 again: the restitution −δ'/v and the contact time.
struct Reference {
  double restitution, duration, max_overlap;
};
Reference integrate(double k, double eta, double r_eff, double m_eff, double v) {
  const double h = 1e-5;
  double x = 0, u = v, t = 0, xmax = 0;
  const auto acc = [&](double xx, double uu) {
    const double a = std::sqrt(std::max(xx, 0.0) * r_eff);
    return -(k * a * xx + eta * m_eff * a * uu) / m_eff;
  };
  for (long long n = 0; n < 100000000; ++n) {
    const double k1x = u, k1u = acc(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (n > 0 && xn <= 0) {  // back at δ = 0: interpolate the crossing
      const double f = x / (x - xn);
      return {-(u + f * (un - u)) / v, t + f * h, xmax};
    }
    x = xn;
    u = un;
    t += h;
    xmax = std::max(xmax, x);
  }
  return {NAN, NAN, NAN};
}

TEST(HertzMindlin, ForceEnergyAndStiffnessByHand) {
  const ContactParams c = hertz_contact(0.5, 0.4);
  // E* = 50 / (2 (1 − 0.09)) = 27.4725…, k = (4/3) E*; R* = 0.25 (two unit disks), m* = 0.5.
  const double e_star = 50 / (2 * (1 - 0.09)), k = 4.0 / 3.0 * e_star;
  EXPECT_NEAR(NormalHertzMaterial::stiffness(c), k, 1e-13);
  const ContactGeometry g{0.01, -0.02, 0.25, 0.5};
  const double a = std::sqrt(0.01 * 0.25);
  EXPECT_NEAR(NormalHertzMaterial::force(c, g), k * a * 0.01 + 0.5 * 0.5 * a * 0.02, 1e-15);
  EXPECT_NEAR(NormalHertzMaterial::elastic_energy(c, g), 0.4 * k * a * 0.01 * 0.01, 1e-17);
  // The energy is the force's integral: d/dδ of (2/5) k sqrt(R*) δ^{5/2} is k a δ.
  const double h = 1e-7;
  const ContactGeometry up{0.01 + h, 0, 0.25, 0}, down{0.01 - h, 0, 0.25, 0}, still{0.01, 0, 0.25, 0};
  EXPECT_NEAR((NormalHertzMaterial::elastic_energy(c, up) - NormalHertzMaterial::elastic_energy(c, down)) / (2 * h),
              NormalHertzMaterial::force(c, still), 1e-9);
  // Mindlin: G* = E / (4 (2 − ν)(1 + ν)), k_t = 8 G* a; the first step of a sticking contact.
  const double g_star = 50 / (4 * 1.7 * 1.3), kt = 8 * g_star * a;
  EXPECT_NEAR(TangentialMindlin::stiffness(c, g), kt, 1e-13);
  const auto stick = TangentialMindlin::force(c, g, 0.0, 1e-3, 1.0, 0.01);
  EXPECT_FALSE(stick.sliding);
  EXPECT_DOUBLE_EQ(stick.spring, 1e-5);
  EXPECT_NEAR(stick.force, -kt * 1e-5 - 1.0 * 0.5 * 0.5 * a * 1e-3, 1e-15);
  // Sliding: the force at μ|f_n|, the spring holding exactly that limit with the damping.
  const auto slide = TangentialMindlin::force(c, g, 1.0, 1e-3, 1e-3, 0.01);
  EXPECT_TRUE(slide.sliding);
  EXPECT_NEAR(slide.force, -0.4 * 1e-3, 1e-18);
  EXPECT_NEAR(-kt * slide.spring - 1.0 * 0.5 * 0.5 * a * 1e-3, slide.force, 1e-15);
  // At the first touch (a = 0) there is no spring to keep.
  const auto first = TangentialMindlin::force(c, ContactGeometry{0.0, 0, 0.25, 0.5}, 0.0, 1e-3, 0.0, 0.01);
  EXPECT_EQ(first.spring, 1e-5);  // sticks: |0| ≤ 0
  EXPECT_TRUE(std::isfinite(first.force));
}

TEST(HertzMindlin, ClosedFormOfTheUndampedCollision) {
  const ContactParams c = hertz_contact(0.0);
  const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  EXPECT_NEAR(0.8 * beta, 2.9432, 1e-4);  // the constant of t_c = 2.9432 δ_max / v
  for (double d : {1.0, 0.7}) {
    const double m_eff = d * d / 2, r_eff = d / 4, v = 2 * kSpeed;
    const double dmax = NormalHertzMaterial::elastic_max_overlap(c, r_eff, m_eff, v);
    const double tc = NormalHertzMaterial::elastic_contact_time(c, r_eff, m_eff, v);
    const Reference ref = integrate(NormalHertzMaterial::stiffness(c), 0.0, r_eff, m_eff, v);
    EXPECT_NEAR(ref.max_overlap, dmax, 1e-6 * dmax) << "d = " << d;
    EXPECT_NEAR(ref.duration, tc, 1e-4 * tc) << "d = " << d;
    EXPECT_NEAR(ref.restitution, 1.0, 1e-6) << "d = " << d;
    for (double dt : {1e-3, 2e-4}) {
      double worst_e = 0, worst_t = 0, worst_overlap = 0;
      for (int k = 0; k < 8; ++k) {
        const Collision col = collide(d, dt, 0.0, (k + 0.37) / 8);
        worst_e = std::max(worst_e, std::fabs(col.restitution - 1));
        worst_t = std::max(worst_t, std::fabs(col.duration - tc));
        worst_overlap = std::max(worst_overlap, std::fabs(col.max_overlap / dmax - 1));
      }
      std::printf("d = %.1f, dt = %g: t_c %.5f (closed form %.5f), delta_max %.5f; worst |e - 1| %.2e, "
                  "|t_c error| %.2e, overlap error %.2e\n",
                  d, dt, tc, tc, dmax, worst_e, worst_t, worst_overlap);
      EXPECT_LT(worst_e, 1e-6) << "energy not kept, d = " << d << ", dt = " << dt;
      EXPECT_LE(worst_t, 2 * dt + 1e-9) << "d = " << d << ", dt = " << dt;
      EXPECT_LT(worst_overlap, 2e-3) << "d = " << d << ", dt = " << dt;
    }
  }
}

TEST(HertzMindlin, DampedCollisionMatchesAnIndependentIntegration) {
  for (double eta : {0.5, 2.0}) {
    const ContactParams c = hertz_contact(eta);
    const double d = 1.0, m_eff = 0.5, r_eff = 0.25, v = 2 * kSpeed;
    const Reference ref = integrate(NormalHertzMaterial::stiffness(c), eta, r_eff, m_eff, v);
    double mean_e = 0, worst_t = 0;
    const int phases = 8;
    for (int k = 0; k < phases; ++k) {
      const Collision col = collide(d, 2e-4, eta, (k + 0.37) / phases);
      mean_e += col.restitution / phases;
      worst_t = std::max(worst_t, std::fabs(col.duration - ref.duration));
    }
    std::printf("eta_n0 = %g: e %.5f (RK4 %.5f), t_c error %.2e of %.4f\n", eta, mean_e, ref.restitution, worst_t,
                ref.duration);
    EXPECT_GT(ref.restitution, 0.05);
    EXPECT_LT(ref.restitution, 0.99);
    EXPECT_NEAR(mean_e, ref.restitution, 1e-3 * ref.restitution) << "eta = " << eta;
    EXPECT_LE(worst_t, 2 * 2e-4 + 1e-9) << "eta = " << eta;
  }
}

TEST(HertzMindlin, TheOneListCompilesOnlyItsPairs) {
  bool found = false;
  with_contact(NormalLaw::hertz_material, TangentialLaw::mindlin, [&]<class C>() {
    found = true;
    EXPECT_TRUE(C::needs_mass);
    EXPECT_TRUE(C::needs_effective_radius);
    EXPECT_TRUE(C::friction);
  });
  EXPECT_TRUE(found);
  // Hertz with the linear Cundall–Strack spring is no listed pair: refused, not run.
  using Fn = void (*)();
  EXPECT_EQ(with_contact(NormalLaw::hertz_material, TangentialLaw::cundall_strack, []<class C>() -> Fn { return +[] {}; }),
            nullptr);
  EXPECT_FALSE((Contact<NormalLinearDashpot, TangentialCundallStrack>::needs_mass));
  ContactParams c = hertz_contact(0.5, 0.5);
  EXPECT_EQ(describe(minimal_effects(c, DriveParams{}, false, false)), "hertz_material+mindlin");
  c.mu = 0;
  EXPECT_EQ(describe(minimal_effects(c, DriveParams{}, false, false)), "hertz_material+frictionless");
}

// The reference overlap of a protocol run's time-step limit (stability.hpp,
// packing_reference_overlap) assumes no lasting contact of a packing under P̂ carries more than
// kPackingForceFactor × P̂ d0 (the growth is held to its own, kGrowthForce). Measured on the
// paper's protocol with Hertz at three P̂ (N = 400, the draft preset's fast cycles and growth,
// μ = 1), each at 0.97 × the limit validate() holds it to: unsheared, the largest
// normal force of the relaxed packing (every 50 steps after the relaxation); sheared at
// γ0,eff = 0.1, the strongest drive of the paper's grid, a healthy run to the end. Growth and a
// fast drive give brief larger peaks (collisions lasting a few steps, too short to grow an
// instability): they are printed, not bounded.
struct LargestForce : StepObserver {
  std::vector<std::pair<long long, double>> seen;  // (step, largest normal force)
  void on_step(const State& s, const EffectSet& e, const StepSettings& settings) override {
    double here = 0;
    for (const FrameContact& c : capture_frame(s, e, settings).contacts) here = std::max(here, c.normal);
    seen.emplace_back(s.step, here);
  }
  double largest_after(long long step) const {
    double f = 0;
    for (const auto& [k, force] : seen)
      if (k > step) f = std::max(f, force);
    return f;
  }
};

TEST(HertzMindlin, HertzPackingStaysBelowItsReferenceOverlap) {
  for (double pressure : {2e-5, 2e-4, 2e-3}) {
    for (double gamma : {0.0, 0.1}) {
      ProtocolParams p = preset_params("draft");
      p.normal_law = 1;
      p.pressure = pressure;
      p.gamma = gamma;
      p.dt = 0.9;  // the limit validate() holds the run to, from its refusal's text
      try {
        validate(p);
      } catch (const InvalidParameter& e) {
        const std::string what = e.what();
        p.dt = 0.97 * std::stod(what.substr(what.find("below ") + 6));
      }
      LargestForce largest;
      largest.every = 50;
      RunControl control;
      control.observer = &largest;
      const ProtocolResult r = run_protocol(p, control);  // UnstableRun would fail the test
      const long long grown = p.growth_steps + p.growth_steps / 4;
      const double relaxed = largest.largest_after(grown + r.relaxation.steps) / pressure;
      std::printf("P = %g, gamma = %g, dt = %.4f: largest force %.3g P d0 after the relaxation, %.3g in the growth "
                  "and relaxation; delta_phi %.2e\n",
                  pressure, gamma, p.dt, relaxed, largest.largest_after(-1) / pressure, r.delta_phi);
      EXPECT_TRUE(r.relaxation.converged);
      EXPECT_TRUE(std::isfinite(r.delta_phi));
      if (gamma == 0) {
        EXPECT_LT(relaxed, 0.6 * kPackingForceFactor) << "P = " << pressure;
        EXPECT_GT(relaxed, 1.0) << "some contact carries more than the mean";
      }
    }
  }
}

}  // namespace
}  // namespace dilatancy
