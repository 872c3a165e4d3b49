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
#include "dilatancy/step/wall_motion.hpp"

namespace dilatancy {

template <class Contact, bool HasWalls, class Pressure, class Oscillation, class BodyForce>
struct Stepper {
  using Pairs = PairForces<Contact, HasWalls>;
  using Bulk = BulkIntegrator<Contact, BodyForce>;
  using Wall = WallMotion<Pressure, Oscillation>;

  static void run(State& s, const StepSettings& set, long long steps, StepSums& sums,
                  ContactObservation* observe) {
    refresh_hot(s, 0, s.n_total());  // callers may have changed the arrays
    const Avx512PairLoop avx512 =
        avx512_pair_loop_selected()
            ? avx512_pair_loop(Contact::Normal::id, Contact::Tangential::id, HasWalls)
            : nullptr;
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
      } else {
        Pairs::fast(s, set, avx512);
      }
      moved2 = last ? Bulk::template step<true>(s, set) : Bulk::template step<false>(s, set);
      if constexpr (HasWalls) moved2 = std::max(moved2, Wall::step(s, set, sums, last));
      s.time += set.dt;
      ++s.step;
    }
    sync_bulk_from_hot<Contact::spin>(s);
  }
};

}  // namespace dilatancy
