// Parameters: defaults are valid, every range is enforced with the field named, and the time
// step is held below the stability limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <dilatancy/engine.hpp>
#include <dilatancy/stability.hpp>

namespace dilatancy {
namespace {

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.field();
  }
  return "(no error)";
}

Scene testing_floor() {
  Scene sc;
  sc.lx = 1000;
  sc.contact.xi_n = sc.contact.xi_t = 0;
  WallsSpec w;
  w.diameter = 1000;
  w.y_bottom = -500;
  w.y_top = 520;
  sc.walls = w;
  sc.gravity_y = -0.1;
  DiskSpec d;
  d.x = 500;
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
  p.dt = 0.3;  // above the tangential limit 0.158 of a 0.7–0.7 pair
  EXPECT_EQ(field_of([&] { validate(p); }), "dt");
  p.mu = 0;  // the normal limit alone is 0.407
  EXPECT_NO_THROW(validate(p));
  p = ProtocolParams{};
  p.frequency = 0.05;  // 20 steps per cycle at dt 0.05... minus a hair
  p.dt = 1.0 / (0.05 * 19);
  EXPECT_NE(field_of([&] { validate(p); }), "(no error)");
  p = ProtocolParams{};
  p.frequency = 0.01;
  p.samples_per_cycle = 5000;  // more than 2000 steps per cycle
  EXPECT_EQ(field_of([&] { validate(p); }), "samples_per_cycle");
}

TEST(Stability, LimitsOfTheStiffestContact) {
  const ContactParams c;  // kn = 1, kt = 0.5, ξ = 1
  // Normal mode of a 0.7–0.7 pair: m_eff = 0.245, ω0² = 4.08, β = 2.04.
  EXPECT_NEAR(stable_dt_limit(c, 0.7, false), 0.4071, 1e-3);
  EXPECT_NEAR(stable_dt_limit(c, 0.7, true), 0.1581, 1e-3);
  ContactParams undamped = c;
  undamped.xi_n = undamped.xi_t = 0;
  // Without damping: 2/ω0 = 2 sqrt(m_eff/kn).
  EXPECT_NEAR(stable_dt_limit(undamped, 1.0, false), 2 * std::sqrt(0.5), 1e-12);
}

TEST(Stability, TheBoundIsSharpForAnUndampedContact) {
  // A unit disk on a rigid floor, undamped, held on it by gravity: one mode with ω0 = 1, so
  // symplectic Euler is stable for Δt < 2 (mode_dt_limit) and grows without bound above it.
  EXPECT_NEAR(mode_dt_limit(1.0, 0.0, 1.0), 2.0, 1e-12);
  for (double factor : {0.98, 1.02}) {
    Scene sc = testing_floor();
    SceneSetup s = prepare_scene(sc);
    s.settings.dt = factor * 2.0;  // past the pair bound that prepare_scene enforces
    StepSums sums;
    bool blew_up = false;
    try {
      for (int k = 0; k < 2000; ++k) {
        ContactObservation obs;
        advance(s.state, s.effects, s.settings, 1, sums, &obs);
      }
    } catch (const UnstableRun&) {
      blew_up = true;
    }
    EXPECT_EQ(blew_up, factor > 1) << "dt = " << factor << " x limit";
  }
  Scene sc = testing_floor();
  sc.dt = 1.5;  // above the pair limit 2 sqrt(1/2) = 1.414 that the scene is checked against
  EXPECT_EQ(field_of([&] { prepare_scene(sc); }), "dt");
}

}  // namespace
}  // namespace dilatancy
