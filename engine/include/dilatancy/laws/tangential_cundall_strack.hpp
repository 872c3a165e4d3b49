#pragma once
// Cundall–Strack tangential spring with history and a Coulomb limit, eq. (9) of Ishima &
// Hayakawa (2021); Cundall & Strack, Géotechnique 29, 47 (1979).
//
// Conventions (as in Luding, Granular Matter 10, 235 (2008), sec. 2.2, and LAMMPS
// `gran_sub_mod_tangential.cpp`, linear_history):
//  * The stored spring is kept tangent as the contact turns by rotating it onto the current
//    tangent plane at constant length (Luding 2008 eq. 17). In 2D the tangent plane is the
//    single direction t = ẑ × n, so the rotated spring is one signed scalar ξ along t: storing
//    the scalar *is* that rotation, with no projection error.
//  * Each step the spring grows by the tangential velocity at the contact: ξ ← ξ + c_t Δt.
//  * Trial force f_t* = −kt ξ − ξt c_t. If |f_t*| ≤ μ|f_n| the contact sticks, f_t = f_t*.
//    Otherwise it slides: f_t = μ|f_n| sign(f_t*) and the spring is reset so that spring plus
//    damping give exactly the limit, ξ = −(f_t + ξt c_t)/kt (Luding 2008 sec. 2.2.1;
//    LAMMPS linear_history: history = −(F_t − F_damp)/k with F_damp = −ξt c_t).
//  * |f_n| includes the normal damping, as in LAMMPS's `gran/hooke/history`.
// The same code runs in a branch-free loop: the selects compile to blends.
#include <cmath>

#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct TangentialCundallStrack {
  static constexpr TangentialLaw id = TangentialLaw::cundall_strack;
  static constexpr const char* name = "cundall_strack";
  static constexpr int history_size = 1;  // ξ, one scalar along t
  static constexpr bool needs_spin = true;
  static constexpr bool needs_effective_radius = false;
  static constexpr bool needs_effective_mass = false;
  // Without friction the law is the none law: minimal_effects then compiles it out.
  static constexpr bool needed(const ContactParams& c) { return c.mu > 0.0; }

  struct Result {
    double force;   // f_t, along t
    double spring;  // updated ξ
    bool sliding;
  };

  // spring: stored ξ; tangential_velocity: c_t of i relative to j along t; normal_force: f_n.
  static inline Result force(const ContactParams& c, double spring, double tangential_velocity,
                             double normal_force, double dt) {
    const double xi = spring + tangential_velocity * dt;
    const double trial = -c.kt * xi - c.xi_t * tangential_velocity;
    const double limit = c.mu * std::fabs(normal_force);
    const bool sliding = std::fabs(trial) > limit;
    const double f = sliding ? std::copysign(limit, trial) : trial;
    // × (1/kt), not ÷ kt: the reciprocal is loop-invariant and hoisted out of the pair loop,
    // where a division per pair stalled it (exact for the paper's kt = 1/2).
    const double xi_new = sliding ? -(f + c.xi_t * tangential_velocity) * (1.0 / c.kt) : xi;
    return {f, xi_new, sliding};
  }
  // The contact's form (contact.hpp): the linear spring sees none of the geometry.
  static inline Result force(const ContactParams& c, const ContactGeometry&, double spring,
                             double tangential_velocity, double normal_force, double dt) {
    return force(c, spring, tangential_velocity, normal_force, dt);
  }
  static inline double elastic_energy(const ContactParams& c, double spring) {
    return 0.5 * c.kt * spring * spring;
  }
  static inline double elastic_energy(const ContactParams& c, const ContactGeometry&, double spring) {
    return elastic_energy(c, spring);
  }
  // Its time-step limit's data (stability.hpp): the sticking spring, the same at every overlap.
  static inline LinearisedLaw linearised(const ContactParams& c, const ContactGeometry&) { return {c.kt, c.xi_t}; }
  // How far a force exceeds the Coulomb bound, |f_t| − μ|f_n|: ≤ 0 up to round-off.
  static inline double coulomb_excess(const ContactParams& c, double force, double normal_force) {
    return std::fabs(force) - c.mu * std::fabs(normal_force);
  }
};

}  // namespace dilatancy
