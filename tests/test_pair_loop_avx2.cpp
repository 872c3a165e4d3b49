// The AVX2 form of the pair loop (engine/src/pair_loop_avx2.cpp, issue 19) against the portable
// loop it stands in for: on the same list, the forces, torques and springs agree to round-off
// (not to the bit: r and 1/r and the fused multiply-adds round their own way), with and without
// friction, between walls and in a periodic box; and its split form (a team member's: pushes
// on second disks past direct_below spilled, added afterwards) gives exactly the unsplit sums.
// Skipped where the CPU has no AVX2 (or the build no hand-vectorised loops).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <dilatancy/neighbor_list.hpp>
#include <dilatancy/placement.hpp>
#include <dilatancy/protocol.hpp>
#include <dilatancy/stepper.hpp>

#include "prepared_step.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

using testing::Frictional;
using testing::Frictionless;
using Prepared = testing::PreparedStep;

// The protocol's sheared walled packing (as PairLoops.FastLoopMatchesAPlainReferenceLoop in
// test_conservation.cpp makes it), sorted in cell order, with a fresh list.
Prepared sheared_walled_packing(double mu) {
  const ProtocolResult r = run_protocol(testing::sheared_walled_params(mu));
  Prepared p{r.final_state, r.final_settings};
  build_pairs(p.state);
  refresh_hot(p.state, 0, p.state.n_total());
  return p;
}

// A periodic box (no walls: the other instantiation), relaxed and then stirred so that the
// dashpots and springs see velocities and spins.
Prepared stirred_periodic_packing(double mu) {
  SceneSetup s = prepare_scene(testing::periodic_packing(300, 0.86, 0.0, mu, 7));
  StepSums sums;
  advance(s.state, s.effects, s.settings, 3000, sums);  // shed the placement overlaps
  Random rng(11);
  auto& p = s.state.particles;
  for (std::size_t i = 0; i < s.state.n_bulk; ++i) {
    p.ux[i] = 1e-2 * (2 * rng.uniform() - 1);
    p.uy[i] = 1e-2 * (2 * rng.uniform() - 1);
    p.spin[i] = 1e-2 * (2 * rng.uniform() - 1);
  }
  build_pairs(s.state);
  refresh_hot(s.state, 0, s.state.n_total());
  return Prepared{s.state, s.settings};
}

struct Sums {
  std::vector<ForceRow> force;
  std::vector<double> history;
  std::size_t vector_pairs = 0;  // pairs the AVX2 loop did (the portable loop the rest)
  std::size_t spilled = 0;
};

template <class C, bool HasWalls>
Sums portable_sums(Prepared p) {
  using Loop = PairForces<C, HasWalls>;
  clear_forces(p.state);
  const PairLoopArgs q = Loop::args(p.state, p.settings, 0, p.state.pairs.size());
  Loop::template portable<false>(q, 0);
  return Sums{p.state.particles.force, p.state.pairs.history};
}

// The AVX2 loop and the portable remainder, as PairForces::fast and the sweeps (step/sweep.hpp) run them.
// direct_below > 0: the split form, its spills added after the loop as the team adds them.
template <class C, bool HasWalls>
Sums avx2_sums(Prepared p, std::uint32_t direct_below = 0) {
  using Loop = PairForces<C, HasWalls>;
  const bool split = direct_below > 0;
  const VectorPairLoop avx2 = avx2_pair_loop(C::Normal::id, C::Tangential::id, HasWalls, split);
  EXPECT_NE(avx2, nullptr);
  if (!avx2) return {};
  clear_forces(p.state);
  PairLoopArgs q = Loop::args(p.state, p.settings, 0, p.state.pairs.size());
  SpillList spill;
  q.direct_below = direct_below;
  q.spill = &spill;
  const std::size_t done = avx2(q);
  if (split) {
    Loop::template portable<true>(q, done);
  } else {
    Loop::template portable<false>(q, done);
  }
  for (const SpilledForce& e : spill) {
    ForceRow& f = p.state.particles.force[e.disk];
    f.fx_second += e.force.fx;
    f.fy_second += e.force.fy;
    f.ft_second += e.force.ft;
  }
  return Sums{p.state.particles.force, p.state.pairs.history, done, spill.size()};
}

// Largest differences of the per-disk force, torque and of the springs, against the largest
// per-disk force (forces, torques) and the largest spring of `want`.
void expect_round_off(const Prepared& p, const Sums& got, const Sums& want, const char* what) {
  const auto& radius = p.state.particles.radius;
  double scale = 0, worst_force = 0, worst_torque = 0;
  for (std::size_t i = 0; i < p.state.n_total(); ++i) {
    const ForceRow &g = got.force[i], &w = want.force[i];
    scale = std::max({scale, std::fabs(w.fx()), std::fabs(w.fy())});
    worst_force = std::max({worst_force, std::fabs(g.fx() - w.fx()), std::fabs(g.fy() - w.fy())});
    worst_torque = std::max(worst_torque, std::fabs(Frictional::torque(radius[i], g.ft_sum()) -
                                                    Frictional::torque(radius[i], w.ft_sum())));
  }
  double spring_scale = 0, worst_spring = 0;
  for (std::size_t k = 0; k < want.history.size(); ++k) {
    spring_scale = std::max(spring_scale, std::fabs(want.history[k]));
    worst_spring = std::max(worst_spring, std::fabs(got.history[k] - want.history[k]));
  }
  std::printf("%s: %zu pairs (%zu by the AVX2 loop), largest force %.3e, worst difference: "
              "force %.2e, torque %.2e; largest spring %.3e, worst difference %.2e\n",
              what, want.history.size(), got.vector_pairs, scale, worst_force, worst_torque,
              spring_scale, worst_spring);
  ASSERT_GT(scale, 0.0) << what;
  EXPECT_GT(got.vector_pairs, want.history.size() / 2) << what << ": the AVX2 loop did most pairs";
  EXPECT_LT(worst_force, 1e-12 * scale) << what;
  EXPECT_LT(worst_torque, 1e-12 * scale) << what;
  EXPECT_LE(worst_spring, 1e-12 * spring_scale) << what;
}

// Every field of every row and spring the same bits.
void expect_same_sums(const Sums& got, const Sums& want, const char* what) {
  ASSERT_EQ(got.force.size(), want.force.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < want.force.size(); ++i) {
    const ForceRow &g = got.force[i], &w = want.force[i];
    differing += (g.fx_first != w.fx_first || g.fy_first != w.fy_first || g.ft_first != w.ft_first ||
                  g.fx_second != w.fx_second || g.fy_second != w.fy_second ||
                  g.ft_second != w.ft_second)
                     ? 1
                     : 0;
  }
  EXPECT_EQ(differing, 0u) << what << ": disks whose sums differ";
  EXPECT_EQ(got.history, want.history) << what;
}

template <class C, bool HasWalls>
void check(const Prepared& p, const char* what) {
  const Sums want = portable_sums<C, HasWalls>(p);
  const Sums got = avx2_sums<C, HasWalls>(p);
  expect_round_off(p, got, want, what);
  // Split in the middle of the disks: the disks at or past it receive their second-half pushes
  // only as spills, added afterwards in pair order, the order the unsplit loop adds them in, so
  // every sum is the same to the bit.
  const Sums split = avx2_sums<C, HasWalls>(p, static_cast<std::uint32_t>(p.state.n_total() / 2));
  EXPECT_GT(split.spilled, 0u) << what;
  expect_same_sums(split, got, what);
}

bool skip() { return !avx2_available() || !avx2_pair_loop(NormalLaw::linear_dashpot, TangentialLaw::none, true); }

TEST(PairLoopAvx2, MatchesThePortableLoopOnAShearedWalledPacking) {
  if (skip()) GTEST_SKIP() << "no AVX2 pair loop on this CPU or in this build";
  const Prepared frictional = sheared_walled_packing(1.0);
  ASSERT_GT(frictional.state.pairs.size(), 800u) << "enough pairs for many batches";
  check<Frictional, true>(frictional, "walls, mu 1");
  const Prepared frictionless = sheared_walled_packing(0.0);
  ASSERT_GT(frictionless.state.pairs.size(), 800u);
  check<Frictionless, true>(frictionless, "walls, mu 0");
}

TEST(PairLoopAvx2, MatchesThePortableLoopInAPeriodicBox) {
  if (skip()) GTEST_SKIP() << "no AVX2 pair loop on this CPU or in this build";
  const Prepared frictional = stirred_periodic_packing(0.5);
  ASSERT_GT(frictional.state.pairs.size(), 400u);
  check<Frictional, false>(frictional, "periodic, mu 0.5");
  const Prepared frictionless = stirred_periodic_packing(0.0);
  check<Frictionless, false>(frictionless, "periodic, mu 0");
}

}  // namespace
}  // namespace dilatancy
