// One run's steps on a team of threads (stepper.hpp, run_team): equal to the one-thread steps
// to round-off, the same bits for the same thread count, and one thread where the bulk is small.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/scene.hpp"
#include "dilatancy/stepper.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

// A sheared packing between the walls at constant pressure, N = 3200 (big enough for two and
// three threads), sorted in cell order as the protocol runs it.
const ProtocolResult& sheared(double mu) {
  static ProtocolResult frictional, frictionless;
  ProtocolResult& r = mu > 0 ? frictional : frictionless;
  if (r.final_state.n_bulk == 0) {
    ProtocolParams p = testing::one_fast_cycle(3200, mu, 0.1);
    p.relax_max_steps = 20000;
    r = run_protocol(p);
  }
  return r;
}

State run_steps(const ProtocolResult& r, int threads, long long steps) {
  State s = r.final_state;
  StepSettings set = r.final_settings;
  set.threads = threads;
  StepSums sums;
  // In chunks, as the protocol runs, so the observed last step of each is covered too.
  for (long long done = 0; done < steps; done += 100) {
    ContactObservation obs;
    advance(s, r.shear_effects, set, 100, sums, &obs);
  }
  return s;
}

double worst_position_difference(const State& a, const State& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.n_total(); ++i)
    worst = std::max({worst, std::fabs(a.particles.x[i] - b.particles.x[i]),
                      std::fabs(a.particles.y[i] - b.particles.y[i])});
  return worst;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(Threads, TeamStepsEqualOneThreadToRoundOff) {
  for (double mu : {1.0, 0.0}) {
    const ProtocolResult& r = sheared(mu);
    ASSERT_EQ(step_threads(r.final_state, [] { StepSettings s; s.threads = 2; return s; }()), 2);
    const State one = run_steps(r, 1, 1000);
    ASSERT_GT(one.pairs.builds, r.final_state.pairs.builds) << "the steps must rebuild the list";
    for (int threads : {2, 3}) {
      const State team = run_steps(r, threads, 1000);
      ASSERT_EQ(team.particles.tag, one.particles.tag) << "the same rebuilds, the same order";
      const double worst = worst_position_difference(one, team);
      std::printf("mu %g, %d threads: worst position difference after 1000 steps %.2e d0, %lld "
                  "builds\n", mu, threads, worst, team.pairs.builds - r.final_state.pairs.builds);
      EXPECT_LT(worst, 1e-10) << "mu " << mu << ", " << threads << " threads";
      double worst_v = 0, scale = 0;
      for (std::size_t i = 0; i < one.n_bulk; ++i) {
        worst_v = std::max(worst_v, std::fabs(one.particles.vx[i] - team.particles.vx[i]));
        worst_v = std::max(worst_v, std::fabs(one.particles.spin[i] - team.particles.spin[i]));
        scale = std::max(scale, std::fabs(one.particles.vx[i]));
      }
      EXPECT_LT(worst_v, 1e-8 * scale) << "mu " << mu << ", " << threads << " threads";
    }
  }
}

// The rebuild's pair search on a team (neighbor_list.hpp): the serial build's list, bit for
// bit — pairs, their order, each disk's first pair, the carried springs and the reordering.
// Every array the build writes, compared with the serial build's.
void expect_same_build(const State& team, const State& serial, const std::string& what) {
  EXPECT_EQ(team.pairs.first, serial.pairs.first) << what;
  EXPECT_EQ(team.pairs.second, serial.pairs.second) << what;
  EXPECT_EQ(team.pairs.begin, serial.pairs.begin) << what;
  EXPECT_TRUE(same_bits(team.pairs.history, serial.pairs.history)) << what;
  EXPECT_EQ(team.particles.tag, serial.particles.tag) << what;
  const auto& a = team.particles;
  const auto& b = serial.particles;
  for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy, &Particles::spin,
                     &Particles::ux, &Particles::uy, &Particles::radius, &Particles::inv_mass,
                     &Particles::inv_inertia, &Particles::x_at_build, &Particles::y_at_build})
    EXPECT_TRUE(same_bits(a.*field, b.*field)) << what;
}

TEST(Threads, TeamBuildIsTheSerialBuild) {
  for (double mu : {1.0, 0.0}) {
    State base = run_steps(sheared(mu), 1, 200);  // springs to carry, disks out of cell order
    for (int members : {2, 3, 5}) {
      State serial = base, team = base;
      build_pairs(serial);
      build_pairs(team, &team_of(members));
      ASSERT_GT(serial.pairs.size(), 1000u);
      expect_same_build(team, serial, std::to_string(members) + " members, mu " + std::to_string(mu));
      if (mu > 0) {
        const auto carried = std::count_if(team.pairs.history.begin(), team.pairs.history.end(),
                                           [](double h) { return h != 0; });
        EXPECT_GT(carried, 100) << "the springs must have been carried";
      }
    }
  }
  // A periodic box (no walls, y wrapped too), sorted and in the scene's order, its disks
  // moved past the box's edges so the build wraps them.
  for (bool sorted : {true, false}) {
    SceneSetup scene = prepare_scene(testing::periodic_packing(2400, 0.86, 0.0, 0.5, 5));
    scene.state.pairs.sort_spatially = sorted;
    StepSums sums;
    advance(scene.state, scene.effects, scene.settings, 300, sums);
    auto& p = scene.state.particles;
    for (std::size_t i = 0; i < scene.state.n_bulk; i += 7) {
      p.x[i] += scene.state.box.lx;
      p.y[i] -= scene.state.box.ly;
    }
    for (int members : {2, 3}) {
      State serial = scene.state, team = scene.state;
      build_pairs(serial);
      build_pairs(team, &team_of(members));
      ASSERT_GT(serial.pairs.size(), 1000u);
      expect_same_build(team, serial, std::string("periodic, ") + (sorted ? "sorted, " : "unsorted, ") +
                                          std::to_string(members) + " members");
    }
  }
}

TEST(Threads, SameThreadCountSameBits) {
  const ProtocolResult& r = sheared(1.0);
  const State a = run_steps(r, 2, 600), b = run_steps(r, 2, 600);
  EXPECT_TRUE(same_bits(a.particles.x, b.particles.x));
  EXPECT_TRUE(same_bits(a.particles.y, b.particles.y));
  EXPECT_TRUE(same_bits(a.particles.vx, b.particles.vx));
  EXPECT_TRUE(same_bits(a.particles.spin, b.particles.spin));
  EXPECT_TRUE(same_bits(a.pairs.history, b.pairs.history));
}

// A whole protocol run on two threads: finite, on two threads, and its δφ within the scatter
// of the one-thread run's (another path through the same packing, as a new seed would be).
TEST(Threads, ProtocolOnTwoThreadsIsWithinTheOneThreadScatter) {
  ProtocolParams p = testing::one_fast_cycle(2000, 0.5, 0.05);
  p.transient_cycles = 1;
  p.measured_cycles = 4;
  p.relax_max_steps = 20000;
  RunControl two;
  two.threads = 2;
  const ProtocolResult r1 = run_protocol(p), r2 = run_protocol(p, two);
  EXPECT_EQ(r1.threads, 1);
  EXPECT_EQ(r2.threads, 2);
  ASSERT_TRUE(std::isfinite(r2.delta_phi) && std::isfinite(r2.delta_phi_err));
  const double sigma = std::hypot(r1.delta_phi_err, r2.delta_phi_err);
  std::printf("delta_phi: one thread %.3e +- %.1e, two threads %.3e +- %.1e\n", r1.delta_phi,
              r1.delta_phi_err, r2.delta_phi, r2.delta_phi_err);
  EXPECT_LT(std::fabs(r2.delta_phi - r1.delta_phi), 5 * sigma + 1e-4);
  RunControl bad;
  bad.threads = 0;
  EXPECT_THROW(run_protocol(p, bad), InvalidParameter);
}

TEST(Threads, SmallBulkRunsOnOneThread) {
  State s;
  s.n_bulk = kMinDisksPerThread * 2 - 1;
  StepSettings set;
  set.threads = 4;
  EXPECT_EQ(step_threads(s, set), 1);
  s.n_bulk = kMinDisksPerThread * 2;
  EXPECT_EQ(step_threads(s, set), 2);
  s.n_bulk = kMinDisksPerThread * 100;
  EXPECT_EQ(step_threads(s, set), 4);
  set.threads = 1;
  EXPECT_EQ(step_threads(s, set), 1);
}

}  // namespace
}  // namespace dilatancy
