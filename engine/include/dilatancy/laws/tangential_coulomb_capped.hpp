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

namespace dilatancy {

struct TangentialCoulombCapped {
  static constexpr TangentialLaw id = TangentialLaw::coulomb_capped;
  static constexpr const char* name = "coulomb_capped";
  static constexpr int history_size = 1;  // ξ = δ_t, one scalar along t
  static constexpr bool needs_spin = true;
  static constexpr bool needed(const ContactParams& c) { return c.mu > 0.0; }

  struct Result {
    double force;   // f_t, along t
    double spring;  // updated ξ
    bool sliding;
  };

  static inline Result force(const ContactParams& c, double spring, double tangential_velocity,
                             double normal_force, double dt) {
    const double xi = spring + tangential_velocity * dt;
    const double trial = -c.kt * xi - c.xi_t * tangential_velocity;
    const double limit = c.mu * std::fabs(normal_force);
    const bool sliding = std::fabs(trial) >= limit;  // eq. (9): sticks where f_t < μ f_n
    const double f = sliding ? std::copysign(limit, trial) : trial;
    return {f, xi, sliding};
  }
  static inline double elastic_energy(const ContactParams& c, double spring) {
    return 0.5 * c.kt * spring * spring;
  }
  static inline double coulomb_excess(const ContactParams& c, double force, double normal_force) {
    return std::fabs(force) - c.mu * std::fabs(normal_force);
  }
};

}  // namespace dilatancy
