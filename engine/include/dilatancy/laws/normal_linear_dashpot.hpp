#pragma once
// Linear spring-dashpot normal force, eq. (8) of Ishima & Hayakawa (2021):
//   f_n = kn δ − ξn v_n,   δ = d_ij − r_ij,  acting while r_ij ≤ d_ij  (eq. (7), Θ(0) = 1).
// The contact ends when δ returns to zero, not when f_n does, so f_n may be attractive at the
// end of a collision (the paper's footnote; Pöschel & Schwager, "Computational Granular
// Dynamics", 2005, sec. 3.1). This choice sets e_n = exp(−πβ/ω).
#include <cmath>
#include <limits>
#include <numbers>

#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct NormalLinearDashpot {
  static constexpr NormalLaw id = NormalLaw::linear_dashpot;
  static constexpr const char* name = "linear_dashpot";
  static constexpr bool needs_effective_radius = false;
  static constexpr bool needs_effective_mass = false;

  static inline double force(const ContactParams& c, const ContactGeometry& g) {
    return c.kn * g.overlap - c.xi_n * g.normal_velocity;
  }
  static inline double elastic_energy(const ContactParams& c, const ContactGeometry& g) {
    return 0.5 * c.kn * g.overlap * g.overlap;
  }
  // Its time-step limit's data (stability.hpp): eq. (8) is linear, the same at every overlap.
  static inline LinearisedLaw linearised(const ContactParams& c, const ContactGeometry&) { return {c.kn, c.xi_n}; }
  // The overlap at which the spring carries `force`.
  static inline double overlap_at_force(const ContactParams& c, double, double force) { return force / c.kn; }

  // overlap: δ; normal_velocity: (v_i − v_j)·n with n from j to i (negative when approaching).
  static inline double force(const ContactParams& c, double overlap, double normal_velocity) {
    return c.kn * overlap - c.xi_n * normal_velocity;
  }
  static inline double elastic_energy(const ContactParams& c, double overlap) {
    return 0.5 * c.kn * overlap * overlap;
  }

  // The law's closed form for a head-on collision of two disks of reduced mass m_eff without
  // friction: δ obeys the damped oscillator m_eff δ'' = −kn δ − ξn δ', with β = ξn/(2 m_eff)
  // and ω = sqrt(kn/m_eff − β²). The contact lasts half a period, t_c = π/ω, and the normal
  // restitution is e_n = exp(−πβ/ω) (Pöschel & Schwager 2005, sec. 3.1; the same formula as
  // LAMMPS gran_sub_mod_damping.cpp and MercuryDPM's LinearViscoelasticNormalSpecies). An
  // overdamped contact (β ≥ sqrt(kn/m_eff)) never rebounds: e_n = 0, t_c = ∞.
  static inline double angular_frequency(const ContactParams& c, double m_eff) {
    const double beta = c.xi_n / (2 * m_eff);
    const double w2 = c.kn / m_eff - beta * beta;
    return w2 > 0 ? std::sqrt(w2) : 0.0;
  }
  static inline double contact_time(const ContactParams& c, double m_eff) {
    const double w = angular_frequency(c, m_eff);
    return w > 0 ? std::numbers::pi / w : std::numeric_limits<double>::infinity();
  }
  static inline double restitution(const ContactParams& c, double m_eff) {
    const double w = angular_frequency(c, m_eff);
    return w > 0 ? std::exp(-std::numbers::pi * (c.xi_n / (2 * m_eff)) / w) : 0.0;
  }
};

}  // namespace dilatancy
