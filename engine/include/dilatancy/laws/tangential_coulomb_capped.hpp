#pragma once
// Eq. (9) of Ishima & Hayakawa (2021) read literally: the Cundall–Strack spring ξ (the
// tangential displacement δ_t) grows by c_t Δt every step, and the force is the trial force
// f_t* = −kt ξ − ξt c_t where |f_t*| < μ|f_n|, else μ|f_n| along f_t* — the force is capped, the
// spring is NOT truncated. Against TangentialCundallStrack (the spring reset to the Coulomb
// limit on sliding, Luding 2008 sec. 2.2.1, which the paper cites): a contact that has slid
// remembers all of its displacement, so after a reversal it keeps sliding until ξ has unwound.
// A reading the paper leaves open (issue 29; ProtocolParams::slip_rule); everything else, the
// stored scalar along t included, is TangentialCundallStrack's.
#include <cmath>

#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"
#include "dilatancy/laws/tangential_cundall_strack.hpp"

namespace dilatancy {

// Cundall–Strack's but for the force on sliding: its history, spin, needed(), Result, energy
// and Coulomb check are inherited.
struct TangentialCoulombCapped : TangentialCundallStrack {
  static constexpr TangentialLaw id = TangentialLaw::coulomb_capped;
  static constexpr const char* name = "coulomb_capped";

  static inline Result force(const ContactParams& c, double spring, double tangential_velocity,
                             double normal_force, double dt) {
    const double xi = spring + tangential_velocity * dt;
    const double trial = -c.kt * xi - c.xi_t * tangential_velocity;
    const double limit = c.mu * std::fabs(normal_force);
    const bool sliding = std::fabs(trial) >= limit;  // eq. (9): sticks where f_t < μ f_n
    const double f = sliding ? std::copysign(limit, trial) : trial;
    return {f, xi, sliding};
  }
  static inline Result force(const ContactParams& c, const ContactGeometry&, double spring,
                             double tangential_velocity, double normal_force, double dt) {
    return force(c, spring, tangential_velocity, normal_force, dt);
  }
};

}  // namespace dilatancy
