#pragma once
// Linear spring-dashpot normal force, eq. (8) of Ishima & Hayakawa (2021):
//   f_n = kn δ n − ξn v_n,   δ = d_ij − r_ij,  acting while r_ij ≤ d_ij  (eq. (7), Θ(0) = 1).
// The contact ends when δ returns to zero, not when f_n does, so f_n may be attractive at the
// end of a collision (the paper's footnote; Pöschel & Schwager, "Computational Granular
// Dynamics", 2005). This choice sets e_n = exp(−πβ/ω).
#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

struct NormalLinearDashpot {
  // overlap: δ; normal_velocity: (v_i − v_j)·n with n from j to i (negative when approaching).
  static inline double force(const ContactParams& c, double overlap, double normal_velocity) {
    return c.kn * overlap - c.xi_n * normal_velocity;
  }
  static inline double elastic_energy(const ContactParams& c, double overlap) {
    return 0.5 * c.kn * overlap * overlap;
  }
};

}  // namespace dilatancy
