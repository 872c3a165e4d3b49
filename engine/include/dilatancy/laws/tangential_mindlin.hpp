#pragma once
// Mindlin's tangential spring with history and a Coulomb limit, as LAMMPS pair granular's
// `tangential mindlin NULL x_γ μ` beside `hertz/material` (LAMMPS manual, pair_style granular;
// gran_sub_mod_tangential.cpp): the Cundall–Strack scheme of tangential_cundall_strack.hpp
// (the spring ξ grows by c_t Δt, the trial force −k_t ξ − ξ_t c_t, capped at μ|f_n| with the
// spring reset to the limit on sliding) with a stiffness and a damping that grow with the
// contact radius a = sqrt(R* δ):
//   k_t = 8 G* a,  G* = E / (4 (2 − ν)(1 + ν))   (two bodies of one material; Mindlin 1949),
//   ξ_t = x_γ η_n0 m* a                          (x_γ times the normal damping's prefactor).
// Mindlin, J. Appl. Mech. 16, 259 (1949); Johnson, "Contact Mechanics" (1985), sec. 7.2.
// Paired with NormalHertzMaterial only (laws.hpp, Contacts).
#include <cmath>

#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct TangentialMindlin {
  static constexpr TangentialLaw id = TangentialLaw::mindlin;
  static constexpr const char* name = "mindlin";
  static constexpr int history_size = 1;  // ξ, one scalar along t
  static constexpr bool needs_spin = true;
  static constexpr bool needs_effective_radius = true;
  static constexpr bool needs_effective_mass = true;
  static constexpr bool needed(const ContactParams& c) { return c.mu > 0.0; }

  struct Result {
    double force;   // f_t, along t
    double spring;  // updated ξ
    bool sliding;
  };

  static inline double shear_modulus(const ContactParams& c) {  // G*
    const double nu = c.hertz.poisson_ratio;
    return c.hertz.youngs_modulus / (4.0 * (2.0 - nu) * (1.0 + nu));
  }
  static inline double contact_radius(const ContactGeometry& g) {
    return std::sqrt((g.overlap > 0.0 ? g.overlap : 0.0) * g.r_eff);
  }
  static inline double stiffness(const ContactParams& c, const ContactGeometry& g) {  // k_t
    return 8.0 * shear_modulus(c) * contact_radius(g);
  }

  static inline Result force(const ContactParams& c, const ContactGeometry& g, double spring,
                             double tangential_velocity, double normal_force, double dt) {
    const double a = contact_radius(g);
    const double kt = 8.0 * shear_modulus(c) * a;
    const double xt = c.hertz.x_gamma * c.hertz.damping * g.m_eff * a;
    const double xi = spring + tangential_velocity * dt;
    const double trial = -kt * xi - xt * tangential_velocity;
    const double limit = c.mu * std::fabs(normal_force);
    const bool sliding = std::fabs(trial) > limit;
    const double f = sliding ? std::copysign(limit, trial) : trial;
    // At a = 0 (the first touch) there is no spring to hold the limit: none is kept.
    const double reset = kt > 0.0 ? -(f + xt * tangential_velocity) / (kt > 0.0 ? kt : 1.0) : 0.0;
    return {f, sliding ? reset : xi, sliding};
  }
  // Its time-step limit's data (stability.hpp): the sticking spring 8 G* a and its dashpot.
  static inline LinearisedLaw linearised(const ContactParams& c, const ContactGeometry& g) {
    const double a = contact_radius(g);
    return {8.0 * shear_modulus(c) * a, c.hertz.x_gamma * c.hertz.damping * g.m_eff * a};
  }
  static inline double elastic_energy(const ContactParams& c, const ContactGeometry& g, double spring) {
    return 0.5 * stiffness(c, g) * spring * spring;
  }
  static inline double coulomb_excess(const ContactParams& c, double force, double normal_force) {
    return std::fabs(force) - c.mu * std::fabs(normal_force);
  }
};

}  // namespace dilatancy
