#pragma once
// One sweep of a step's forces and integration: the pair loop in chunks of kSweepChunk pairs,
// each followed by the integration of the disks it completed, so that a disk is integrated
// while its rows are still in cache from its own pairs, instead of in a second pass over the
// whole state. Above ~200000 disks the state outgrows the last-level cache and a second pass
// fetches every hot and force row from memory again (issue 19: 34.6 ns a particle-step at
// N = 10⁶ against 21.0 at 4000).
//
// Why a disk is complete when the loop reaches it: the list holds pairs (i, j) with i < j,
// ordered by i (neighbor_list.cpp). Once every pair with first disk < d is done, every pair
// touching a disk below d is done — its own, listed under it, and those listing it second,
// listed under a smaller first disk — and no later pair reads its row. So after the pairs
// [k0, k1), the disks below first[k1] are integrated.
//
// The chunks are whole batches of the hand-vectorised loops (kSweepChunk is a multiple of
// them), so every pair is evaluated by the same loop as in one call over the whole list, in
// the same order: the sweep's bits are those of the pair loop then the integrator
// (tests/test_sweep.cpp).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"
#include "dilatancy/step/pair_loop.hpp"

namespace dilatancy {

// Pairs per chunk: ~400 disks' rows (50 kB), well inside L2. A multiple of the AVX-512 loop's
// batch of 32 and the AVX2 loop's 16.
inline constexpr std::size_t kSweepChunk = 1024;

// Disk ranges [begin, end) of a team member's disks, in order.
struct DiskRun {
  std::uint32_t begin, end;
};

// Each team member's disks [lo[m], lo[m+1]) split into early runs (Sweep::member), those no
// pair of an earlier member lists second, and late runs, the rest, integrated after the spills
// are added. A gap shorter than kMinEarlyRun between late disks is made late too (deferring a
// disk is always correct, and each run costs a call). direct_walls: the wall disks the member
// adds to itself, a run of them no other member's pair touches (member 0's bottom wall, as a
// rule; the last member owns all wall disks anyway): the wall disks' pushes are a tenth of a
// member's pushes at N = 4000, and each spill costs several additions. spilling_chunks[c]:
// whether the member's chunk c of pairs (from its first pair on, kSweepChunk each) lists a
// second disk past the member's own (lo[m + 1], but for direct_walls; the last member spills
// none). Made after each rebuild and partition (split_member_runs).
inline constexpr std::uint32_t kMinEarlyRun = 32;
struct MemberRuns {
  std::vector<DiskRun> early, late;
  DiskRun direct_walls{0, 0};
  std::vector<std::uint8_t> spilling_chunks;
};

template <class Pairs, class Bulk>
struct Sweep {
  // The whole step's forces and the bulk's integration on one thread; returns the largest
  // squared displacement since the last build (Bulk::step).
  template <bool KeepForces>
  static double serial(State& s, const StepSettings& set, VectorPairLoop vector_loop) {
    const std::size_t n_pairs = s.pairs.size(), n_bulk = s.n_bulk;
    const std::uint32_t* first = s.pairs.first.data();
    std::size_t integrated = 0;
    double moved2 = 0;
    for (std::size_t k0 = 0; k0 < n_pairs; k0 += kSweepChunk) {
      const std::size_t k1 = std::min(k0 + kSweepChunk, n_pairs);
      const PairLoopArgs q = Pairs::args(s, set, k0, k1);
      Pairs::template portable<false>(q, vector_loop ? vector_loop(q) : 0);
      const std::size_t ready = k1 < n_pairs ? std::min<std::size_t>(first[k1], n_bulk) : n_bulk;
      if (ready > integrated) {
        moved2 = std::max(moved2, Bulk::template step<KeepForces>(s, set, integrated, ready));
        integrated = ready;
      }
    }
    if (integrated < n_bulk)
      moved2 = std::max(moved2, Bulk::template step<KeepForces>(s, set, integrated, n_bulk));
    return moved2;
  }

  // A team member's pairs [from, to) (those of its disks), pushes on disks at or past
  // direct_below spilled (PairLoopArgs::spill), and the integration of runs.early: its disks
  // that no earlier member's pair touches, so complete when its own loop has passed them. The
  // rest of its disks wait for the spills (Stepper::run_team). A chunk with no pair to spill
  // (runs.spilling_chunks: most) goes through the loop without the spill test, which adds
  // the same values. Returns the largest squared displacement of the disks it integrated.
  template <bool KeepForces>
  static double member(State& s, const StepSettings& set, std::size_t from, std::size_t to,
                       std::uint32_t direct_below, SpillList& spill, VectorPairLoop direct_loop,
                       VectorPairLoop split_loop, const MemberRuns& runs) {
    const std::uint32_t* first = s.pairs.first.data();
    const std::vector<DiskRun>& early = runs.early;
    auto run = early.begin();
    std::uint32_t integrated = 0;
    double moved2 = 0;
    // Integrates the early disks below `ready` not integrated yet.
    auto integrate_below = [&](std::uint32_t ready) {
      for (; run != early.end(); ++run) {
        const std::uint32_t a = std::max(integrated, run->begin), b = std::min(run->end, ready);
        if (b > a) {
          moved2 = std::max(moved2, Bulk::template step<KeepForces>(s, set, a, b));
          integrated = b;
        }
        if (ready < run->end) break;  // the run goes on past what is ready
      }
    };
    std::size_t chunk = 0;
    for (std::size_t k0 = from; k0 < to; k0 += kSweepChunk, ++chunk) {
      const std::size_t k1 = std::min(k0 + kSweepChunk, to);
      PairLoopArgs q = Pairs::args(s, set, k0, k1);
      if (runs.spilling_chunks[chunk]) {
        q.direct_below = direct_below;
        q.direct_walls_begin = runs.direct_walls.begin;
        q.direct_walls_end = runs.direct_walls.end;
        q.spill = &spill;
        Pairs::template portable<true>(q, split_loop ? split_loop(q) : 0);
      } else {
        Pairs::template portable<false>(q, direct_loop ? direct_loop(q) : 0);
      }
      if (k1 < to) integrate_below(first[k1]);
    }
    integrate_below(UINT32_MAX);
    return moved2;
  }
};

void split_member_runs(const State& s, const std::vector<std::uint32_t>& lo,
                       std::vector<MemberRuns>& runs, std::vector<std::uint8_t>& late_mark);

}  // namespace dilatancy
