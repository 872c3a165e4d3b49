// Parameters: defaults are valid, every range is enforced with the field named, and the time
// step is held below the stability limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <dilatancy/engine.hpp>
#include <dilatancy/cost_model.hpp>
#include <dilatancy/laws/laws.hpp>
#include <dilatancy/stability.hpp>
#include "field_of.hpp"

namespace dilatancy {
namespace {

using testing::field_of;

Scene testing_floor() {
  Scene sc;
  sc.lx = 1e5;  // one floor disk of diameter 1e5: a plane, locally
  sc.contact.xi_n = sc.contact.xi_t = 0;
  WallsSpec w;
  w.diameter = 1e5;
  w.y_bottom = -5e4;
  w.y_top = 5e4 + 20;
  sc.walls = w;
  sc.gravity_y = -0.1;
  DiskSpec d;
  d.x = 5e4;
  d.y = 0.5 - 0.12;  // rest overlap m g / kn = 0.1, started 0.02 deeper
  sc.particles = {d};
  sc.dt = 0.05;
  return sc;
}

TEST(Params, DefaultsArePapersSettingsAndValid) {
  const ProtocolParams p;
  EXPECT_NO_THROW(validate(p));
  EXPECT_EQ(p.n, 4000);
  EXPECT_EQ(p.dt, 0.05);
  EXPECT_EQ(p.frequency, 1e-4);
  EXPECT_EQ(p.transient_cycles, 10);
  EXPECT_EQ(p.measured_cycles, 10);
  EXPECT_EQ(p.phi_ini, 0.82);
}

TEST(Params, OutOfRangeValuesNameTheirField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* key;
    double value;
  } cases[] = {{"pressure", -1},   {"pressure", 0},      {"pressure", nan}, {"gamma", 2},
               {"gamma", -1e-3},   {"mu", -0.1},         {"mu", inf},       {"n", 0},
               {"n", 4.5},         {"n", 1e9},           {"dt", 0},         {"dt", -0.05},
               {"phi_ini", 0.95},  {"measured_cycles", 0}, {"frequency", 0}, {"seed", -1},
               {"skin", 0},        {"transient_cycles", -1}};
  for (const Case& c : cases) {
    ProtocolParams p;
    EXPECT_EQ(field_of([&] { set_param(p, c.key, c.value); }), c.key) << c.key << " = " << c.value;
    EXPECT_NO_THROW(validate(p)) << "a refused value must leave the parameters unchanged";
  }
  ProtocolParams p;
  EXPECT_EQ(field_of([&] { set_param(p, "pressur", 1e-3); }), "pressur");
}

TEST(Params, CrossFieldConstraints) {
  ProtocolParams p;
  p.n = 402;
  EXPECT_EQ(field_of([&] { validate(p); }), "n");
  p = ProtocolParams{};
  p.dt = 0.08;  // above the packing bound with friction, 0.054
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
  p.mu = 0;  // without friction the packing bound is 0.107
  EXPECT_NO_THROW(validate(p));
  p = ProtocolParams{};
  p.frequency = 0.05;  // 20 steps per cycle at dt 0.05... minus a hair
  p.dt = 1.0 / (0.05 * 19);
  EXPECT_NE(field_of([&] { validate(p); }), "(no error)");
  p = ProtocolParams{};
  p.frequency = 0.01;
  p.samples_per_cycle = 5000;  // more than 2000 steps per cycle
  EXPECT_EQ(field_of([&] { validate(p); }), "samples_per_cycle");
  // N = 4000 at φ_ini = 0.82: N_w = L0 = 53 (sqrt of the disks' area 2309 / 0.82). At γ = 1 the
  // walls' top speed A Ω = 26.5 × 2π f: at f = 1e-2 and dt = 0.05 they move 0.083 per step,
  // past half the skin (0.075): refused; at f = 5e-3, 0.042: accepted.
  EXPECT_EQ(protocol_wall_disks(4000, 0.82), 53);
  p = ProtocolParams{};
  p.gamma = 1;
  p.frequency = 1e-2;
  p.samples_per_cycle = 10;
  EXPECT_EQ(field_of([&] { validate(p); }), "gamma");
  p.frequency = 5e-3;
  EXPECT_NO_THROW(validate(p));
}

TEST(Stability, LimitsOfTheStiffestContact) {
  const ContactParams c;  // kn = 1, kt = 0.5, ξ = 1
  EXPECT_NEAR(stable_dt_limit(c, 0.7, false), 0.2316, 1e-3);
  EXPECT_NEAR(stable_dt_limit(c, 0.7, true), 0.1190, 1e-3);
  EXPECT_GT(stable_dt_limit(c, 0.7, true), 2 * 0.05) << "the paper's dt must have a margin";
  ContactParams undamped = c;
  undamped.xi_n = undamped.xi_t = 0;
  // Without damping the extrapolation does nothing: symplectic Euler's 2/ω0 = 2 sqrt(m_eff/kn).
  EXPECT_NEAR(stable_dt_limit(undamped, 1.0, false), 2 * std::sqrt(0.5), 1e-9);
}

// A disk on a rigid floor, held on it by gravity, perturbed by 1e-6 from rest: small enough
// that the contact stays closed and linear. Just below the bound computed for the scheme the
// perturbation must die out, just above it must grow — in the real stepper, for the normal
// mode (frictionless) and the sticking tangential mode (μ = 10, a kick along the floor). On a
// rigid floor the reduced mass is m itself.
// `law`: the contact's laws and coefficients (μ set here); the disk starts at the law's rest
// overlap, where it carries m g (R* = d/2 on the plane).
double perturbation_growth(const ContactParams& law, double d, bool tangential, double dt) {
  Scene sc = testing_floor();
  const double g = 0.1, m = d * d;
  sc.gravity_y = -g;
  sc.particles[0].diameter = d;
  sc.contact = law;
  sc.contact.mu = tangential ? 10.0 : 0.0;
  const double rest_overlap =
      with_law(NormalLaws{}, law.normal_law, [&]<class L>() { return L::overlap_at_force(law, d / 2, m * g); });
  sc.particles[0].y = d / 2 - rest_overlap;
  const double kick = 1e-6;
  if (tangential) sc.particles[0].vx = kick;
  else sc.particles[0].y -= kick;
  SceneSetup s = prepare_scene(sc);
  s.settings.dt = dt;  // past the pair bound that prepare_scene enforces
  StepSums sums;
  double late = 0;
  // Long enough for a 1.03x instability to grow a thousandfold, short enough that the disk,
  // kicked along the floor, does not roll off the floor disk's crown (a real instability).
  const int steps = 1500;
  for (int k = 0; k < steps; ++k) {
    advance(s.state, s.effects, s.settings, 1, sums);
    const auto& p = s.state.particles;
    // Tangentially, rolling is a free (zero-frequency) mode: watch the slip, not the position.
    const double dev = tangential ? std::fabs(p.vx[0] + 0.5 * d * p.spin[0])
                                  : std::fabs(p.y[0] - (d / 2 - rest_overlap));
    if (dev > 1e-3) return dev / kick;  // grew a thousandfold: unstable, stop while linear
    if (k >= steps - 100) late = std::max(late, dev);
  }
  return late / kick;
}

// Protocol runs are held to the bound of a packing (stability.hpp): a 0.7 disk held by four
// neighbours, with a 10 % margin. Undamped, the cage's normal bound is symplectic Euler's
// 2/ω0 with ω0² = 4 kn / m; the paper's dt = 0.05 stays inside with friction.
TEST(Stability, ProtocolRunsAreHeldToThePackingBound) {
  const ContactParams c;
  EXPECT_NEAR(packing_dt_limit(c, 0.7, false), 0.9 * 0.1190, 1e-3);
  EXPECT_NEAR(packing_dt_limit(c, 0.7, true), 0.9 * 0.0603, 1e-3);
  ContactParams undamped = c;
  undamped.xi_n = undamped.xi_t = 0;
  EXPECT_NEAR(packing_dt_limit(undamped, 1.0, false), 0.9 * 2 * std::sqrt(1.0 / 4), 1e-9);

  ProtocolParams p;  // μ = 1
  p.dt = 0.05;
  EXPECT_NO_THROW(validate(p));
  p.dt = 0.055;
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
  p.mu = 0;
  EXPECT_NO_THROW(validate(p));
  p.dt = 0.1;
  EXPECT_NO_THROW(validate(p));
  p.dt = 0.108;
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
}

TEST(Stability, TheBoundIsSharpInTheStepper) {
  for (bool tangential : {false, true}) {
    for (double xi : {0.0, 1.0}) {
      for (double d : {1.0, 0.7}) {
        if (tangential && xi == 0.0) continue;  // undamped sticking springs never settle
        const double m = d * d;
        const double limit = tangential ? tangential_mode_dt_limit(0.5, xi, m)
                                        : normal_mode_dt_limit(1.0, xi, m);
        ContactParams law = testing_floor().contact;
        law.xi_n = law.xi_t = xi;
        const double below = perturbation_growth(law, d, tangential, 0.97 * limit);
        const double above = perturbation_growth(law, d, tangential, 1.03 * limit);
        std::printf("%s xi %.0f d %.1f: limit %.4f, growth at 0.97x %.3g, at 1.03x %.3g\n",
                    tangential ? "tangential" : "normal", xi, d, limit, below, above);
        if (xi > 0) EXPECT_LT(below, 1.0);
        else EXPECT_LT(below, 10.0);  // undamped: bounded oscillation
        EXPECT_GT(above, 100.0);
      }
    }
  }
  Scene sc = testing_floor();
  sc.dt = 1.5;  // above the pair limit 2 sqrt(1/2) = 1.414 that the scene is checked against
  EXPECT_EQ(field_of([&] { prepare_scene(sc); }), "dt");
}

// Hertz (normal_hertz_material.hpp) stiffens as sqrt(δ): its limit is that of the contact
// linearised at the overlap it rests at (`linearised`: stiffness 2 E* a, dashpots η_n0 m* a and
// x_γ η_n0 m* a, Mindlin's spring 8 G* a). The same floor, the disk at Hertz's rest overlap
// (k sqrt(R*) δ^{3/2} = m g): just below the linearised bound the kick dies out, just above it
// grows, undamped and damped, normal and sticking tangential.
TEST(Stability, HertzsBoundIsThatOfItsLinearisedContactInTheStepper) {
  for (bool tangential : {false, true}) {
    for (double damping : {0.0, 20.0}) {
      if (tangential && damping == 0.0) continue;  // undamped sticking springs never settle
      const double d = 1.0, m = d * d, g = 0.1;
      ContactParams law;
      law.normal_law = NormalLaw::hertz_material;
      law.tangential_law = TangentialLaw::mindlin;
      law.hertz.damping = damping;
      const double rest = NormalHertzMaterial::overlap_at_force(law, d / 2, m * g);
      EXPECT_NEAR(NormalHertzMaterial::force(law, {rest, 0.0, d / 2, m}), m * g, 1e-12);
      const ContactGeometry at_rest{rest, 0.0, d / 2, m};  // on the plane: R* = d/2, m* = m
      const LinearisedLaw n = NormalHertzMaterial::linearised(law, at_rest);
      const LinearisedLaw t = TangentialMindlin::linearised(law, at_rest);
      // By hand: 2 E* a and 8 G* a, a = sqrt(R* δ).
      const double a = std::sqrt(rest * d / 2), nu = law.hertz.poisson_ratio, e = law.hertz.youngs_modulus;
      EXPECT_NEAR(n.stiffness, 2 * e / (2 * (1 - nu * nu)) * a, 1e-12);
      EXPECT_NEAR(t.stiffness, 8 * e / (4 * (2 - nu) * (1 + nu)) * a, 1e-12);
      const double limit = tangential ? tangential_mode_dt_limit(t.stiffness, t.damping, m)
                                      : normal_mode_dt_limit(n.stiffness, n.damping, m);
      const double below = perturbation_growth(law, d, tangential, 0.97 * limit);
      const double above = perturbation_growth(law, d, tangential, 1.03 * limit);
      std::printf("hertz %s eta %.0f: limit %.4f, growth at 0.97x %.3g, at 1.03x %.3g\n",
                  tangential ? "tangential" : "normal", damping, limit, below, above);
      if (damping > 0) EXPECT_LT(below, 1.0);
      else EXPECT_LT(below, 10.0);
      EXPECT_GT(above, 100.0);
    }
  }
  // A scene is held to Hertz's bound at the largest overlap its health check allows, so
  // stiffer than at rest: a dt the linear spring's scene takes is refused.
  Scene sc = testing_floor();
  sc.contact.normal_law = NormalLaw::hertz_material;
  sc.contact.tangential_law = TangentialLaw::mindlin;
  sc.dt = 0.9 * scene_dt_limit(testing_floor().contact, 1.0, false);
  EXPECT_EQ(field_of([&] { prepare_scene(sc); }), "dt");
  sc.dt = 0.99 * scene_dt_limit(sc.contact, 1.0, false, StepSettings{}.max_overlap * 1.0);
  EXPECT_NO_THROW(prepare_scene(sc));
}

// Protocol runs with Hertz: the limit of the packing bound at the overlap of a contact carrying
// 10 P̂ d0 (packing_reference_overlap), so it falls as P̂ rises; the linear spring's is the same
// at every P̂; Hertz refuses slip_rule 1 (Mindlin resets its spring) and a name it does not know.
TEST(Stability, ProtocolRunsWithHertzAreHeldToTheBoundAtTheirPressure) {
  ProtocolParams p;
  p.normal_law = 1;
  const ContactParams hertz = protocol_contact(p);
  const auto limit_at = [&](double pressure) {
    return packing_dt_limit(hertz, 0.7, true, kPackingContacts, packing_reference_overlap(hertz, 0.7, pressure));
  };
  EXPECT_GT(limit_at(2e-5), limit_at(2e-4));
  EXPECT_GT(limit_at(2e-4), limit_at(2e-3));
  // The frictionless growth's bound (kGrowthForce) binds below P̂ ≈ 1e-3: a run at P̂ = 2e-5 is
  // held to it, not to the looser bound of its pressure.
  const double growth = packing_dt_limit(hertz, 0.7, false, kPackingContacts,
                                         NormalHertzMaterial::overlap_at_force(hertz, 0.7 / 4, kGrowthForce));
  ASSERT_LT(growth, limit_at(2e-5));
  ASSERT_GT(growth, limit_at(2e-3));
  p.pressure = 2e-5;
  p.dt = 0.99 * growth;
  EXPECT_NO_THROW(validate(p));
  p.dt = 1.01 * growth;
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
  // The reference overlap carries 10 P̂ by Hertz's law: k sqrt(R*) δ^{3/2} = 10 P̂ d0.
  const ContactParams c = protocol_contact(p);
  const double ref = packing_reference_overlap(c, 0.7, 2e-3);
  EXPECT_NEAR(NormalHertzMaterial::force(c, {ref, 0.0, 0.7 / 4, 0.0}), 10 * 2e-3, 1e-12);
  p.pressure = 2e-3;
  p.dt = 0.99 * limit_at(2e-3);
  EXPECT_NO_THROW(validate(p));
  p.dt = 1.01 * limit_at(2e-3);
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
  p.dt = 0.05;
  p.slip_rule = 1;
  EXPECT_EQ(field_of([&] { validate(p); }), "slip_rule");
  ProtocolParams linear;
  linear.pressure = 2e-5;
  linear.dt = 0.053;
  EXPECT_NO_THROW(validate(linear)) << "the linear spring's bound is P-independent";
  linear.pressure = 0.05;
  EXPECT_NO_THROW(validate(linear));
}

TEST(Params, AChoiceIsGivenByNameOrValue) {
  const ParamSpec& law = *find_param("normal_law");
  ASSERT_EQ(law.choices.size(), 2u);
  EXPECT_STREQ(law.choices[0], "linear_dashpot");
  EXPECT_STREQ(law.choices[1], "hertz_material");
  EXPECT_EQ(choice_value(law, "hertz_material"), 1.0);
  EXPECT_EQ(param_value_from_text(law, "hertz_material"), 1.0);
  EXPECT_EQ(param_value_from_text(law, "0"), 0.0);
  EXPECT_EQ(field_of([&] { param_value_from_text(law, "nan"); }), "normal_law");
  try {
    choice_value(law, "hertz");
    ADD_FAILURE() << "an unknown name is refused";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "normal_law");
    EXPECT_NE(std::string(e.what()).find("linear_dashpot, hertz_material"), std::string::npos) << e.what();
  }
  EXPECT_EQ(field_of([&] { choice_value(*find_param("pressure"), "high"); }), "pressure");
  ProtocolParams p;
  EXPECT_EQ(field_of([&] { set_param(p, "normal_law", 2); }), "normal_law");
  // The protocol's contact: the linear spring's laws by slip_rule, Hertz–Mindlin with its own.
  EXPECT_EQ(protocol_contact(p).tangential_law, TangentialLaw::cundall_strack);
  p.slip_rule = 1;
  EXPECT_EQ(protocol_contact(p).tangential_law, TangentialLaw::coulomb_capped);
  p.slip_rule = 0;
  p.normal_law = 1;
  p.youngs_modulus = 7;
  const ContactParams c = protocol_contact(p);
  EXPECT_EQ(c.normal_law, NormalLaw::hertz_material);
  EXPECT_EQ(c.tangential_law, TangentialLaw::mindlin);
  EXPECT_EQ(c.hertz.youngs_modulus, 7.0);
  EXPECT_EQ(c.mu, p.mu);
}

}  // namespace
}  // namespace dilatancy

// The paper's job (section 2): 10 + 10 cycles at Ω/2π = 1e-4, dt = 0.05 are 4e6 shear steps.
TEST(CostModel, StepsOfThePapersJob) {
  dilatancy::ProtocolParams p;  // the paper's settings
  const auto c = dilatancy::model_cost(p);
  const double expected = 1.25 * 20000 + dilatancy::kRelaxationStepsEstimate + 4e6;
  EXPECT_NEAR(c.steps, expected, 1e-6 * expected);
  EXPECT_NEAR(c.particle_steps, 4000 * expected, 1e-6 * 4000 * expected);
  EXPECT_NEAR(c.seconds, 4000 * expected * dilatancy::kNsPerParticleStepFrictional * 1e-9, 1e-6);
  p.mu = 0;
  EXPECT_LT(dilatancy::model_cost(p).seconds, c.seconds);
  p.relax_max_steps = 1000;  // a capped relaxation costs at most its cap
  EXPECT_NEAR(dilatancy::model_cost(p).steps, 1.25 * 20000 + 1000 + 4e6, 1e-6);
}
