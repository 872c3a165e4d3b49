// Each contact law called directly, the Contact evaluator's conventions (contact.hpp), and the
// one list of laws (laws.hpp) driving minimal_effects, describe and the dispatch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "dilatancy/contact.hpp"
#include "dilatancy/contacts.hpp"
#include "dilatancy/effects.hpp"
#include "dilatancy/laws/laws.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

using Frictional = Contact<NormalLinearDashpot, TangentialCundallStrack>;
using Frictionless = Contact<NormalLinearDashpot, TangentialNone>;

ContactParams paper_contact(double mu) {
  ContactParams c;  // kn = 1, kt = 1/2, ξn = ξt = 1 (paper, section 2)
  c.mu = mu;
  return c;
}

TEST(NormalLinearDashpot, ForceIsSpringMinusDashpot) {
  ContactParams c;
  c.kn = 2.0;
  c.xi_n = 0.5;
  // eq. (8): f_n = kn δ − ξn v_n; approaching (v_n < 0) adds to the repulsion.
  EXPECT_DOUBLE_EQ(NormalLinearDashpot::force(c, 0.01, -0.1), 2.0 * 0.01 + 0.5 * 0.1);
  EXPECT_DOUBLE_EQ(NormalLinearDashpot::force(c, 0.01, 0.1), 2.0 * 0.01 - 0.5 * 0.1);
  EXPECT_DOUBLE_EQ(NormalLinearDashpot::elastic_energy(c, 0.01), 0.5 * 2.0 * 1e-4);
}

// The closed forms against the reference table of shared/notes (e_n = exp(−πβ/ω), t_c = π/ω
// with m = d² for the paper's coefficients): 1–1, 1–0.7, 0.8–0.8, and the overdamped 0.7–0.7.
TEST(NormalLinearDashpot, ClosedFormsMatchTheReferenceTable) {
  const ContactParams c;
  const auto m_eff = [](double di, double dj) {
    const double mi = di * di, mj = dj * dj;
    return mi * mj / (mi + mj);
  };
  EXPECT_NEAR(NormalLinearDashpot::restitution(c, m_eff(1, 1)), std::exp(-std::numbers::pi), 1e-15);
  EXPECT_NEAR(NormalLinearDashpot::contact_time(c, m_eff(1, 1)), std::numbers::pi, 1e-14);
  EXPECT_NEAR(NormalLinearDashpot::restitution(c, m_eff(1, 0.7)), 0.0037, 0.00005);
  EXPECT_NEAR(NormalLinearDashpot::contact_time(c, m_eff(1, 0.7)), 3.68, 0.005);
  EXPECT_NEAR(NormalLinearDashpot::restitution(c, m_eff(0.8, 0.8)), 0.0026, 0.00005);
  EXPECT_NEAR(NormalLinearDashpot::contact_time(c, m_eff(0.8, 0.8)), 3.80, 0.005);
  EXPECT_EQ(NormalLinearDashpot::restitution(c, m_eff(0.7, 0.7)), 0.0);
  EXPECT_EQ(NormalLinearDashpot::contact_time(c, m_eff(0.7, 0.7)),
            std::numeric_limits<double>::infinity());
}

// The closed forms against the law's own force, integrated as an ODE with RK4 at a step far
// below any DEM step, until δ returns to zero (the contact's end in
// eq. (7)), so the two views of the law cannot drift apart.
TEST(NormalLinearDashpot, ClosedFormsAgreeWithTheForceIntegrated) {
  for (double xi : {0.2, 1.0}) {
    ContactParams c;
    c.xi_n = xi;
    const double m_eff = 0.5, v0 = 0.1, h = 1e-4;
    double delta = 0, rate = v0, t = 0;  // δ' = −v_n
    // The repulsion opens the gap: m_eff δ'' = −f_n(δ, v_n = −δ').
    const auto accel = [&](double d, double r) { return -NormalLinearDashpot::force(c, d, -r) / m_eff; };
    do {
      const double k1d = rate, k1r = accel(delta, rate);
      const double k2d = rate + 0.5 * h * k1r, k2r = accel(delta + 0.5 * h * k1d, rate + 0.5 * h * k1r);
      const double k3d = rate + 0.5 * h * k2r, k3r = accel(delta + 0.5 * h * k2d, rate + 0.5 * h * k2r);
      const double k4d = rate + h * k3r, k4r = accel(delta + h * k3d, rate + h * k3r);
      delta += h / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
      rate += h / 6 * (k1r + 2 * k2r + 2 * k3r + k4r);
      t += h;
    } while (delta > 0 && t < 100);
    EXPECT_NEAR(-rate / v0, NormalLinearDashpot::restitution(c, m_eff), 2e-3) << "xi_n = " << xi;
    EXPECT_NEAR(t, NormalLinearDashpot::contact_time(c, m_eff), 2 * h) << "xi_n = " << xi;
  }
}

TEST(TangentialCundallStrack, SticksBelowTheCoulombLimit) {
  const ContactParams c = paper_contact(0.5);
  const double spring = 0.01, ct = 0.02, fn = 1.0, dt = 0.05;
  const auto r = TangentialCundallStrack::force(c, spring, ct, fn, dt);
  // eq. (9): ξ grows by c_t Δt; f_t = −kt ξ − ξt c_t while |f_t| ≤ μ|f_n|.
  const double xi = spring + ct * dt;
  EXPECT_FALSE(r.sliding);
  EXPECT_DOUBLE_EQ(r.spring, xi);
  EXPECT_DOUBLE_EQ(r.force, -c.kt * xi - c.xi_t * ct);
  EXPECT_DOUBLE_EQ(TangentialCundallStrack::elastic_energy(c, xi), 0.5 * c.kt * xi * xi);
}

TEST(TangentialCundallStrack, SlidesAtTheLimitWithTheSpringReset) {
  const ContactParams c = paper_contact(0.5);
  for (double ct : {0.5, -0.5}) {
    const double fn = 0.1, dt = 0.05;
    const auto r = TangentialCundallStrack::force(c, 0.3 * ct, ct, fn, dt);
    EXPECT_TRUE(r.sliding);
    EXPECT_DOUBLE_EQ(std::fabs(r.force), c.mu * fn);
    EXPECT_LT(r.force * ct, 0) << "friction opposes the slip";
    // The reset spring with the damping gives exactly the limit (Luding 2008, sec. 2.2.1).
    EXPECT_NEAR(-c.kt * r.spring - c.xi_t * ct, r.force, 1e-15);
    EXPECT_LE(TangentialCundallStrack::coulomb_excess(c, r.force, fn), 1e-16);
  }
}

// Eq. (9) literally (TangentialCoulombCapped): sliding caps the force and keeps the spring. At
// f_n = 1, μ = 0.5, kt = 1/2, ξt = 1, a contact slipping at c_t = +0.1 sticks while
// |−kt ξ − ξt c_t| < μ f_n, i.e. until ξ = 0.8 (160 steps of c_t Δt = 0.005), and slides on to
// ξ = 2 after 400 steps. Reversed (c_t = −0.1): the reset law sticks at once (its spring sits at
// the limit); the capped law keeps the old force — now along the new slip — while
// −kt ξ + ξt |c_t| <= −μ f_n, i.e. until ξ has unwound to 1.2: 160 steps more.
TEST(TangentialCoulombCapped, KeepsTheSpringWhileSlidingAndSlidesOnAfterAReversal) {
  const ContactParams c = paper_contact(0.5);
  const double fn = 1.0, dt = 0.05, ct = 0.1;
  double capped = 0, reset = 0;
  for (int k = 0; k < 400; ++k) {
    const auto a = TangentialCoulombCapped::force(c, capped, ct, fn, dt);
    const auto b = TangentialCundallStrack::force(c, reset, ct, fn, dt);
    capped = a.spring;
    reset = b.spring;
    if (k >= 161) {  // both slide at the limit once the spring has built up
      ASSERT_TRUE(a.sliding && b.sliding) << "step " << k;
      EXPECT_DOUBLE_EQ(a.force, -c.mu * fn);
      EXPECT_DOUBLE_EQ(b.force, -c.mu * fn);
    }
  }
  EXPECT_NEAR(capped, 400 * ct * dt, 1e-12) << "the spring is the whole tangential displacement";
  EXPECT_NEAR(-c.kt * reset - c.xi_t * ct, -c.mu * fn, 1e-15) << "the reset spring sits at the limit";
  // Reversed: the reset law sticks at the first step.
  EXPECT_FALSE(TangentialCundallStrack::force(c, reset, -ct, fn, dt).sliding);
  int sliding_on = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto a = TangentialCoulombCapped::force(c, capped, -ct, fn, dt);
    capped = a.spring;
    if (!a.sliding) break;
    EXPECT_DOUBLE_EQ(a.force, -c.mu * fn) << "still the old direction: along the new slip";
    ++sliding_on;
  }
  EXPECT_NEAR(sliding_on, 160, 1);
  EXPECT_FALSE(TangentialCoulombCapped::force(c, 0.0, 0.01, fn, dt).sliding);
  EXPECT_DOUBLE_EQ(TangentialCoulombCapped::force(c, 0.01, 0.02, fn, dt).force,
                   TangentialCundallStrack::force(c, 0.01, 0.02, fn, dt).force)
      << "below the limit the two laws are one";
}

TEST(TangentialLaws, NeededOnlyWithFriction) {
  EXPECT_TRUE(TangentialCundallStrack::needed(paper_contact(0.1)));
  EXPECT_FALSE(TangentialCundallStrack::needed(paper_contact(0.0)));
  EXPECT_FALSE(TangentialNone::needed(paper_contact(1.0)));
}

// Disk a above disk b (n = +y, t = −x), overlapping by 0.01, a moving +x and down onto b.
TEST(ContactEvaluator, SignsFollowThePapersConventions) {
  const ContactParams c = paper_contact(1.0);
  const double ra = 0.5, rb = 0.5, dy = 0.99, r = dy, dt = 0.05;
  double spring = 0;
  const auto o = Frictional::evaluate(c, dt, 0.0, dy, r * r, r, 1 / r, 0.01, -0.02, 0.0, ra, 0.0,
                                      0.0, 0.0, rb, 1.0, 1.0, spring);
  EXPECT_TRUE(o.touching);
  EXPECT_NEAR(o.fn, 0.01 + 0.02, 1e-15);        // kn δ − ξn v_n, v_n = −0.02
  EXPECT_NEAR(o.fy, o.fn, 1e-15);               // repulsion pushes a up
  // c_t = (u_a − u_b)·t = −0.01: the spring grows negative, f_t > 0 along t = −x, so the
  // friction on a points against its sliding (+x).
  EXPECT_DOUBLE_EQ(spring, -0.01 * dt);
  EXPECT_GT(o.ft, 0);
  EXPECT_NEAR(o.fx, -o.ft, 1e-15);
  // eq. (6): both disks get −r f_t; the bottom of a, pushed −x, turns a clockwise.
  EXPECT_LT(Frictional::torque(ra, o.ft), 0);
  EXPECT_EQ(Frictional::second_force_sign, -1.0);
  EXPECT_EQ(Frictional::second_ft_sign, 1.0);

  // Apart: no force, and the spring is forgotten.
  const double far = 1.2;
  const auto apart = Frictional::evaluate(c, dt, 0.0, far, far * far, far, 1 / far, 0.01, -0.02,
                                          0.0, ra, 0.0, 0.0, 0.0, rb, 1.0, 1.0, spring);
  EXPECT_FALSE(apart.touching);
  EXPECT_EQ(apart.fx, 0.0);
  EXPECT_EQ(apart.fy, 0.0);
  EXPECT_EQ(spring, 0.0);
}

// Spin alone moves the contact point: two disks touching side by side, a spinning.
TEST(ContactEvaluator, SpinEntersTheContactVelocity) {
  const ContactParams c = paper_contact(1.0);
  const double r = 0.99, dt = 0.05, wa = 0.001, ra = 0.5;  // slow enough to stick
  double spring = 0;
  Frictional::evaluate(c, dt, r, 0.0, r * r, r, 1 / r, 0, 0, wa, ra, 0, 0, 0, 0.5, 1.0, 1.0, spring);
  EXPECT_DOUBLE_EQ(spring, -(ra * wa) * dt);  // c_t = −(r_a ω_a + r_b ω_b)
  double unused = 0;
  const auto o = Frictionless::evaluate(c, dt, r, 0.0, r * r, r, 1 / r, 0, 0, wa, ra, 0, 0, 0, 0.5, 1.0, 1.0, unused);
  EXPECT_EQ(o.ft, 0.0);
  EXPECT_FALSE(Frictionless::friction);
  EXPECT_FALSE(Frictionless::spin);
}

// Coincident centres (r = 0) give finite zeros through inv_r = 1, not NaN.
TEST(ContactEvaluator, CoincidentCentresStayFinite) {
  const ContactParams c = paper_contact(1.0);
  double spring = 0;
  const auto o = Frictional::evaluate(c, 0.05, 0, 0, 0, 0, 1.0, 0.1, 0, 0, 0.5, 0, 0, 0, 0.5, 1.0, 1.0, spring);
  EXPECT_TRUE(std::isfinite(o.fx) && std::isfinite(o.fy) && std::isfinite(o.ft));
  EXPECT_EQ(o.fx, 0.0);
  EXPECT_EQ(o.fy, 0.0);
}

TEST(LawList, DrivesMinimalEffectsAndDescribe) {
  DriveParams drive;
  ContactParams c = paper_contact(0.5);
  EXPECT_EQ(minimal_effects(c, drive, true, true).tangential, TangentialLaw::cundall_strack);
  EXPECT_EQ(describe(minimal_effects(c, drive, true, true)), "cundall_strack+walls+pressure");
  c.mu = 0;
  EXPECT_EQ(minimal_effects(c, drive, true, true).tangential, TangentialLaw::none);
  EXPECT_EQ(describe(minimal_effects(c, drive, false, false)), "frictionless");
  c.mu = 0.5;
  c.tangential_law = TangentialLaw::none;  // chosen frictionless despite μ
  EXPECT_EQ(minimal_effects(c, drive, false, false).tangential, TangentialLaw::none);

  std::string names;
  for (TangentialLaw id : {TangentialLaw::none, TangentialLaw::cundall_strack, TangentialLaw::coulomb_capped,
                           TangentialLaw::mindlin})
    names += with_law(TangentialLaws{}, id, []<class Law>() { return std::string(Law::name) + ";"; });
  EXPECT_EQ(names, "frictionless;cundall_strack;coulomb_capped;mindlin;");
  EXPECT_EQ(with_law(NormalLaws{}, NormalLaw::linear_dashpot, []<class Law>() { return std::string(Law::name); }),
            "linear_dashpot");
}

// The reference path (contact_forces) evaluates the stepper's Contact: on a two-disk scene its
// forces are exactly those of Contact::evaluate.
TEST(LawList, ContactForcesUseTheEvaluator) {
  SceneSetup s = prepare_scene(testing::head_on_pair(1.0, 0.05, -0.02, 0.05));
  const auto contacts = contact_forces(s.state, s.effects, s.settings);
  ASSERT_EQ(contacts.size(), 1u);
  const auto& p = s.state.particles;
  const double dx = p.x[0] - p.x[1], dy = p.y[0] - p.y[1], r2 = dx * dx + dy * dy, r = std::sqrt(r2);
  double spring = 0;
  const auto o = Frictionless::evaluate(s.settings.contact, s.settings.dt, dx, dy, r2, r, 1 / r,
                                        p.ux[0], p.uy[0], 0, p.radius[0], p.ux[1], p.uy[1], 0,
                                        p.radius[1], p.inv_mass[0], p.inv_mass[1], spring);
  EXPECT_EQ(contacts[0].normal, o.fn);
  EXPECT_GT(o.fn, 0);
}

}  // namespace
}  // namespace dilatancy
