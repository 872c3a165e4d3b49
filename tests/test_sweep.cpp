// The step's sweep (step/sweep.hpp): the pair loop in chunks with each chunk's completed disks
// integrated at once gives the same bits as the pair loop over the whole list followed by the
// integrator, on one thread and as a team's members run it (their early disks during their
// loop, the rest after the spills); and the members' runs cover each member's disks once,
// every disk an earlier member pushes on among the late ones.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/placement.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/stepper.hpp"
#include "prepared_step.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

using testing::Frictional;
using testing::Frictionless;
using Prepared = testing::PreparedStep;

// The protocol's sheared walled packing, N = 3200, sorted in cell order: ~8000 pairs, several
// chunks, and springs, velocities and spins that are not zero.
Prepared sheared_walled(double mu) {
  ProtocolParams p = testing::one_fast_cycle(3200, mu, 0.1);
  p.relax_max_steps = 20000;
  const ProtocolResult r = run_protocol(p);
  Prepared out{r.final_state, r.final_settings};
  build_pairs(out.state);
  refresh_hot(out.state, 0, out.state.n_total());
  clear_forces(out.state);
  return out;
}

// A periodic box (y periodic too: the top row's disks pair with the bottom row's), stirred,
// in cell order when `sorted`, else in the scene's order (pairs reach across the whole list).
Prepared stirred_periodic(double mu, bool sorted) {
  SceneSetup s = prepare_scene(testing::periodic_packing(2400, 0.86, 0.0, mu, 5));
  s.state.pairs.sort_spatially = sorted;
  StepSums sums;
  advance(s.state, s.effects, s.settings, 2000, sums);
  Random rng(3);
  auto& p = s.state.particles;
  for (std::size_t i = 0; i < s.state.n_bulk; ++i) {
    p.ux[i] = p.vx[i] = 1e-2 * (2 * rng.uniform() - 1);
    p.uy[i] = p.vy[i] = 1e-2 * (2 * rng.uniform() - 1);
    p.spin[i] = 1e-2 * (2 * rng.uniform() - 1);
  }
  build_pairs(s.state);
  refresh_hot(s.state, 0, s.state.n_total());
  clear_forces(s.state);
  return Prepared{s.state, s.settings};
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same_state(const State& got, const State& want, const char* what) {
  const Particles &g = got.particles, &w = want.particles;
  EXPECT_TRUE(same_bits(g.hot, w.hot)) << what << ": rows";
  EXPECT_TRUE(same_bits(g.vx, w.vx) && same_bits(g.vy, w.vy)) << what << ": velocities";
  EXPECT_TRUE(same_bits(g.force, w.force)) << what << ": force rows";
  EXPECT_TRUE(same_bits(got.pairs.history, want.pairs.history)) << what << ": springs";
}

template <class C, bool HasWalls>
struct Parts {
  using Pairs = PairForces<C, HasWalls>;
  using Bulk = BulkIntegrator<C, BodyForceNone>;
  using Sweeps = Sweep<Pairs, Bulk>;
  using Step = Stepper<C, HasWalls, PressureNone, OscillationNone, BodyForceNone>;
};

// Three steps (no rebuild between: the list stays) the two ways, the last keeping its forces.
template <class C, bool HasWalls>
void check_serial(const Prepared& p, const char* what) {
  using P = Parts<C, HasWalls>;
  ASSERT_GT(p.state.pairs.size(), 3 * kSweepChunk) << what << ": several chunks";
  for (VectorPairLoop loop : {vector_pair_loop(C::Normal::id, C::Tangential::id, HasWalls), VectorPairLoop{}}) {
    State two_pass = p.state, swept = p.state;
    for (int step = 0; step < 3; ++step) {
      const bool keep = step == 2;
      P::Pairs::fast(two_pass, p.settings, loop);
      const double want = keep ? P::Bulk::template step<true>(two_pass, p.settings, 0, two_pass.n_bulk)
                               : P::Bulk::template step<false>(two_pass, p.settings, 0, two_pass.n_bulk);
      const double got = keep ? P::Sweeps::template serial<true>(swept, p.settings, loop)
                              : P::Sweeps::template serial<false>(swept, p.settings, loop);
      EXPECT_EQ(got, want) << what << ": the largest displacement";
    }
    expect_same_state(swept, two_pass, what);
  }
}

// The members' runs cover [lo[m], lo[m+1]) once, in order, and every disk an earlier member's
// pair lists second is late.
void check_runs(const State& s, const std::vector<std::uint32_t>& lo, const std::vector<MemberRuns>& runs,
                const char* what) {
  std::vector<int> covered(s.n_bulk, 0);
  std::vector<char> early(s.n_bulk, 0);
  for (std::size_t m = 0; m + 1 < lo.size(); ++m) {
    for (const DiskRun& r : runs[m].early) {
      EXPECT_LT(r.begin, r.end) << what;
      for (std::uint32_t d = r.begin; d < r.end; ++d) ++covered[d], early[d] = 1;
    }
    for (const DiskRun& r : runs[m].late)
      for (std::uint32_t d = r.begin; d < r.end; ++d) ++covered[d];
    for (const auto* list : {&runs[m].early, &runs[m].late})
      for (const DiskRun& r : *list) EXPECT_TRUE(r.begin >= lo[m] && r.end <= lo[m + 1]) << what << ": member " << m;
    // A chunk marked as spilling none lists no second disk past the member's own.
    const std::uint32_t from = s.pairs.begin[lo[m]], to = s.pairs.begin[lo[m + 1]];
    const std::uint32_t own_end = m + 2 < lo.size() ? lo[m + 1] : static_cast<std::uint32_t>(s.n_total());
    ASSERT_EQ(runs[m].spilling_chunks.size(), (to - from + kSweepChunk - 1) / kSweepChunk) << what;
    const DiskRun walls = runs[m].direct_walls;
    if (walls.end > walls.begin) {
      EXPECT_TRUE(m + 2 < lo.size() && walls.begin >= s.n_bulk && walls.end <= s.n_total()) << what;
      std::size_t others = 0;  // pairs of other members that list one of m's own wall disks
      for (std::size_t o = 0; o + 1 < lo.size(); ++o)
        for (std::uint32_t k = s.pairs.begin[lo[o]]; o != m && k < s.pairs.begin[lo[o + 1]]; ++k)
          others += s.pairs.second[k] >= walls.begin && s.pairs.second[k] < walls.end;
      EXPECT_EQ(others, 0u) << what << ": member " << m << "'s wall disks touched by another member";
    }
    auto spills = [&](std::uint32_t j) { return j >= own_end && (j < walls.begin || j >= walls.end); };
    std::size_t wrong_chunks = 0;
    for (std::uint32_t k = from; k < to; ++k)
      wrong_chunks += spills(s.pairs.second[k]) && !runs[m].spilling_chunks[(k - from) / kSweepChunk];
    EXPECT_EQ(wrong_chunks, 0u) << what << ": member " << m << ", pairs to spill in a chunk marked as spilling none";
  }
  std::size_t wrong = 0;
  for (std::size_t d = 0; d < s.n_bulk; ++d) wrong += covered[d] != 1;
  EXPECT_EQ(wrong, 0u) << what << ": disks not in exactly one run";
  std::size_t touched_early = 0;
  for (std::size_t m = 0; m + 1 < lo.size(); ++m)
    for (std::uint32_t k = s.pairs.begin[lo[m]]; k < s.pairs.begin[lo[m + 1]]; ++k) {
      const std::uint32_t j = s.pairs.second[k];
      touched_early += j >= lo[m + 1] && j < s.n_bulk && early[j];
    }
  EXPECT_EQ(touched_early, 0u) << what << ": early disks an earlier member pushes on";
}

// A team's step emulated member after member on this thread: the members' split loops, then
// the spills, then the integrator (the two-pass team step), against the members' sweeps, then
// the spills, then their late runs. Members in order is a valid schedule: a member reads the
// rows of its own and later disks only, and integrates early only disks no earlier member reads.
template <class C, bool HasWalls>
void check_team(const Prepared& p, int members, bool expect_early, const char* what) {
  using P = Parts<C, HasWalls>;
  const VectorPairLoop loop = vector_pair_loop(C::Normal::id, C::Tangential::id, HasWalls, true),
                       direct_loop = vector_pair_loop(C::Normal::id, C::Tangential::id, HasWalls);
  std::vector<std::uint32_t> lo(static_cast<std::size_t>(members) + 1);
  P::Step::partition(p.state, lo);
  std::vector<MemberRuns> runs;
  std::vector<std::uint8_t> marks;
  split_member_runs(p.state, lo, runs, marks);
  check_runs(p.state, lo, runs, what);
  if constexpr (HasWalls) {  // member 0's pairs hold the bottom rows: it adds to the bottom wall itself
    EXPECT_GE(runs[0].direct_walls.end - runs[0].direct_walls.begin,
              static_cast<std::uint32_t>(p.state.walls.disks_per_wall) / 2) << what;
  }
  std::size_t early_disks = 0;
  for (const MemberRuns& r : runs)
    for (const DiskRun& e : r.early) early_disks += e.end - e.begin;
  if (expect_early) {
    EXPECT_GT(early_disks, p.state.n_bulk / 2) << what << ": most disks integrated early";
  }

  auto add_spills = [&](State& s, const std::vector<SpillList>& spills, int m) {
    const std::uint32_t a = lo[m], b = m + 1 < members ? lo[m + 1] : static_cast<std::uint32_t>(s.n_total());
    for (int earlier = 0; earlier < m; ++earlier)
      for (const SpilledForce& e : spills[earlier])
        if (e.disk >= a && e.disk < b) {
          ForceRow& f = s.particles.force[e.disk];
          f.fx_second += e.force.fx;
          f.fy_second += e.force.fy;
          f.ft_second += e.force.ft;
        }
  };
  auto owned_end = [&](const State& s, int m) {
    return m + 1 < members ? lo[m + 1] : static_cast<std::uint32_t>(s.n_total());
  };
  State two_pass = p.state, swept = p.state;
  for (int step = 0; step < 2; ++step) {
    std::vector<SpillList> spills_a(members), spills_b(members);
    double want = 0, got = 0;
    for (int m = 0; m < members; ++m) {
      PairLoopArgs q = P::Pairs::args(two_pass, p.settings, two_pass.pairs.begin[lo[m]], two_pass.pairs.begin[lo[m + 1]]);
      q.direct_below = owned_end(two_pass, m);
      q.spill = &spills_a[m];
      P::Pairs::template portable<true>(q, loop ? loop(q) : 0);
    }
    for (int m = 0; m < members; ++m) add_spills(two_pass, spills_a, m);
    want = P::Bulk::template step<false>(two_pass, p.settings, 0, two_pass.n_bulk);

    for (int m = 0; m < members; ++m)
      got = std::max(got, P::Sweeps::template member<false>(swept, p.settings, swept.pairs.begin[lo[m]],
                                                            swept.pairs.begin[lo[m + 1]], owned_end(swept, m),
                                                            spills_b[m], direct_loop, loop, runs[m]));
    for (int m = 0; m < members; ++m) {
      add_spills(swept, spills_b, m);
      for (const DiskRun& r : runs[m].late)
        got = std::max(got, P::Bulk::template step<false>(swept, p.settings, r.begin, r.end));
    }
    EXPECT_EQ(got, want) << what << ": the largest displacement";
  }
  expect_same_state(swept, two_pass, what);
}

TEST(Sweep, SerialSweepIsThePairLoopThenTheIntegrator) {
  check_serial<Frictional, true>(sheared_walled(1.0), "walls, mu 1");
  check_serial<Frictionless, true>(sheared_walled(0.0), "walls, mu 0");
  check_serial<Frictional, false>(stirred_periodic(0.5, true), "periodic, mu 0.5");
}

TEST(Sweep, MembersSweepsAreTheTwoPassTeamStep) {
  const Prepared walled = sheared_walled(1.0);
  for (int members : {2, 3, 5}) {
    const std::string what = "walls, mu 1, " + std::to_string(members) + " members";
    check_team<Frictional, true>(walled, members, true, what.c_str());
  }
  const Prepared frictionless = sheared_walled(0.0);
  check_team<Frictionless, true>(frictionless, 2, true, "walls, mu 0, 2 members");
  // y periodic: the last member's top rows pair with member 0's bottom rows and wait.
  check_team<Frictional, false>(stirred_periodic(0.5, true), 3, true, "periodic, sorted, 3 members");
  // Unsorted: pairs reach across the list; most disks wait, and the bits still agree.
  check_team<Frictional, false>(stirred_periodic(0.5, false), 3, false, "periodic, unsorted, 3 members");
}

}  // namespace
}  // namespace dilatancy
