#pragma once
// The compiled stepper: one specialisation per effect set (effects.hpp), composed of its
// stages (step/): the pair loop over one Contact<Normal, Tangential> (contact.hpp), the bulk's
// integrator, the walls' motion. Symplectic Euler, as in the paper: v ← v + Δt F(x(t), ·)/m,
// then x(t+Δt) = x(t) + Δt v.
//
// Translational velocity-dependent forces (the dashpots, and the tangential spring's growth)
// are evaluated with the velocity *at the time of the positions*, u(t) = v + (Δt/2) a(t−Δt),
// not with the stored v. In symplectic Euler v is the velocity over the step just taken, i.e.
// at t − Δt/2 (x(t) − x(t−Δt) = Δt v); using it for the damping makes the dissipation first
// order in Δt and, for the strongly damped contacts of the paper, moves the restitution
// coefficient far from its closed form at the paper's Δt (tests/test_collision.cpp measures
// both). Conservative forces and the update of x and v are unchanged, so the scheme stays
// symplectic for the undamped system.
//
// Spins are NOT extrapolated. u = v + (Δt/2)a makes the damping a two-step (Adams–Bashforth-2
// like) scheme whose bound for a purely dissipative mode is γΔt < 1 instead of explicit
// Euler's 2. The rotational damping of a small disk is stiff (ξt R²/I = 2ξt/m per contact,
// 4.1 for d = 0.7); with the spin extrapolated at the paper's Δt = 0.05 the friction of a
// relaxed packing chatters (tests/test_friction.cpp, RelaxedPackingAtThePapersStepDoesNotChatter).
//
// Included by simulation.cpp; the microbenchmark and the pair-loop tests include it too.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dilatancy/contact.hpp"
#include "dilatancy/drivers/body_force_constant.hpp"
#include "dilatancy/drivers/body_force_none.hpp"
#include "dilatancy/drivers/oscillation_none.hpp"
#include "dilatancy/drivers/oscillation_sine.hpp"
#include "dilatancy/drivers/pressure_control.hpp"
#include "dilatancy/drivers/pressure_none.hpp"
#include "dilatancy/laws/laws.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/observables.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/step/hot_rows.hpp"
#include "dilatancy/step/integrator.hpp"
#include "dilatancy/step/pair_loop.hpp"
#include "dilatancy/step/sweep.hpp"
#include "dilatancy/step/team.hpp"
#include "dilatancy/step/wall_motion.hpp"

namespace dilatancy {

template <class Contact, bool HasWalls, class Pressure, class Oscillation, class BodyForce>
struct Stepper {
  using Pairs = PairForces<Contact, HasWalls>;
  using Bulk = BulkIntegrator<Contact, BodyForce>;
  using Wall = WallMotion<Pressure, Oscillation>;
  using Sweeps = Sweep<Pairs, Bulk>;

  static void run(State& s, const StepSettings& set, long long steps, StepSums& sums,
                  ContactObservation* observe) {
    const int threads = step_threads(s, set);
    if (threads > 1) return run_team(s, set, steps, sums, observe, team_of(threads));
    refresh_hot(s, 0, s.n_total());  // callers may have changed the arrays
    const VectorPairLoop vector_loop =
        vector_pair_loop(Contact::Normal::id, Contact::Tangential::id, HasWalls);
    // Largest squared displacement since the last build, kept by the integrator so the
    // rebuild test costs no pass of its own (Verlet: rebuild past half the skin).
    const double limit2 = 0.25 * s.pairs.skin * s.pairs.skin;
    double moved2 = needs_rebuild(s) ? 2 * limit2 + 1 : 0.0;
    // The pair loop adds to zeroed rows. The integrator and the walls zero each row as they
    // read it (no pass of its own), except in the last step: the forces of a run's last step
    // are left for the caller (checks, pictures), and cleared here at the next run's start.
    // A rebuild renumbers rows while they are all zero.
    clear_forces(s);
    for (long long n = 0; n < steps; ++n) {
      if (moved2 > limit2) {
        sync_bulk_from_hot<Contact::spin>(s);  // the build reads (and wraps, and reorders) the flat arrays
        build_pairs(s);
        refresh_hot(s, 0, s.n_total());  // the build wraps positions into the box
      }
      const bool last = n == steps - 1;
      if (observe && last) {
        *observe = ContactObservation{};
        Pairs::observed(s, set, observe);
        moved2 = Bulk::template step<true>(s, set, 0, s.n_bulk);
      } else {
        // The pair loop and the integration in one sweep (step/sweep.hpp).
        moved2 = last ? Sweeps::template serial<true>(s, set, vector_loop)
                      : Sweeps::template serial<false>(s, set, vector_loop);
      }
      if constexpr (HasWalls) moved2 = std::max(moved2, Wall::step(s, set, sums, last));
      s.time += set.dt;
      ++s.step;
    }
    sync_bulk_from_hot<Contact::spin>(s);
  }

  // The same steps on a team of threads. Member m owns the bulk disks [lo[m], lo[m+1]) (the
  // last member the wall disks too), ranges cut so that each holds about as many pairs (the
  // list is ordered by first disk). Its pairs are the pairs whose first disk it owns; it adds
  // to its own disks directly and spills a push on a later member's disk (SpillList). After a
  // barrier each member adds the spills aimed at its disks, in member and pair order, then
  // integrates those disks; the rest of its disks (no earlier member's pair touches them) it
  // integrates during its pair loop, as the serial sweep does (step/sweep.hpp; MemberRuns
  // says which are which). Every sum runs in an order fixed by the list and the team's size,
  // so a run is bit-for-bit the same for the same thread count; against one thread the second
  // halves of spilled-to disks are summed in another order (round-off: docs/performance.md, "Threads").
  // The rebuild runs on the team too (the same list; neighbor_list.cpp); the walls and the
  // observed step stay on the calling thread.
  static void run_team(State& s, const StepSettings& set, long long steps, StepSums& sums,
                       ContactObservation* observe, StepTeam& team) {
    const int members = team.size();
    refresh_hot(s, 0, s.n_total());
    const VectorPairLoop direct_loop = vector_pair_loop(Contact::Normal::id, Contact::Tangential::id, HasWalls),
                         split_loop = vector_pair_loop(Contact::Normal::id, Contact::Tangential::id, HasWalls, true);
    const double limit2 = 0.25 * s.pairs.skin * s.pairs.skin;
    double moved2 = needs_rebuild(s) ? 2 * limit2 + 1 : 0.0;
    clear_forces(s);
    std::vector<std::uint32_t> lo(static_cast<std::size_t>(members) + 1);
    std::vector<SpillList> spills(static_cast<std::size_t>(members));
    std::vector<double> moved(static_cast<std::size_t>(members));
    std::vector<MemberRuns> runs;
    std::vector<std::uint8_t> late_mark;
    if (!s.pairs.begin.empty()) {
      partition(s, lo);
      split_member_runs(s, lo, runs, late_mark);
    }
    bool keep_forces = false;
    auto job = [&](int m) {
      const std::uint32_t first_disk = lo[m], end_disk = lo[m + 1];
      const std::uint32_t owned_end = m + 1 < members ? end_disk : static_cast<std::uint32_t>(s.n_total());
      SpillList& spill = spills[m];
      spill.clear();
      const std::size_t from = s.pairs.begin[first_disk], to = s.pairs.begin[end_disk];
      moved[m] = keep_forces ? Sweeps::template member<true>(s, set, from, to, owned_end, spill, direct_loop,
                                                             split_loop, runs[m])
                             : Sweeps::template member<false>(s, set, from, to, owned_end, spill, direct_loop,
                                                              split_loop, runs[m]);
      team.sync();
      ForceRow* force = s.particles.force.data();
      for (int earlier = 0; earlier < m; ++earlier)
        for (const SpilledForce& e : spills[earlier])
          if (e.disk >= first_disk && e.disk < owned_end) {
            ForceRow& f = force[e.disk];
            f.fx_second += e.force.fx;
            f.fy_second += e.force.fy;
            f.ft_second += e.force.ft;
          }
      for (const DiskRun& r : runs[m].late)
        moved[m] = std::max(moved[m], keep_forces ? Bulk::template step<true>(s, set, r.begin, r.end)
                                                  : Bulk::template step<false>(s, set, r.begin, r.end));
    };
    for (long long n = 0; n < steps; ++n) {
      if (moved2 > limit2) {
        split_range(&team, s.n_bulk, [&](int, std::size_t i0, std::size_t i1) {
          sync_bulk_from_hot<Contact::spin>(s, i0, i1);
        });
        build_pairs(s, &team);
        split_range(&team, s.n_total(), [&](int, std::size_t i0, std::size_t i1) { refresh_hot(s, i0, i1); });
        partition(s, lo);
        split_member_runs(s, lo, runs, late_mark);
      }
      const bool last = n == steps - 1;
      if (observe && last) {
        *observe = ContactObservation{};
        Pairs::observed(s, set, observe);
        moved2 = Bulk::template step<true>(s, set, 0, s.n_bulk);
      } else {
        keep_forces = last;
        team.run(job);
        moved2 = *std::max_element(moved.begin(), moved.end());
      }
      if constexpr (HasWalls) moved2 = std::max(moved2, Wall::step(s, set, sums, last));
      s.time += set.dt;
      ++s.step;
    }
    sync_bulk_from_hot<Contact::spin>(s);
  }

  // lo[m]: the first bulk disk of member m, the cuts placed at equal shares of the pairs.
  static void partition(const State& s, std::vector<std::uint32_t>& lo) {
    const std::size_t members = lo.size() - 1, pairs = s.pairs.size();
    const auto begin = s.pairs.begin.begin(), bulk_end = begin + static_cast<std::ptrdiff_t>(s.n_bulk);
    lo.front() = 0;
    lo.back() = static_cast<std::uint32_t>(s.n_bulk);
    for (std::size_t m = 1; m < members; ++m) {
      const std::size_t share = pairs * m / members;
      const auto cut = std::lower_bound(begin, bulk_end, static_cast<std::uint32_t>(share));
      lo[m] = std::max(lo[m - 1], static_cast<std::uint32_t>(cut - begin));
    }
  }
};

}  // namespace dilatancy
