#pragma once
// Hertz's normal force with viscoelastic damping, as LAMMPS pair granular's `hertz/material E
// η_n0 ν` with its default `damping viscoelastic` (LAMMPS manual, pair_style granular; the
// sub-models gran_sub_mod_normal.cpp and gran_sub_mod_damping.cpp):
//   a = sqrt(R* δ)                       the contact radius,
//   E* = E / (2 (1 − ν²))                two bodies of one material,
//   f_n = (4/3) E* a δ − η_n0 m* a v_n   (v_n < 0 while approaching).
// R* and m* are the pair's effective radius and mass (contact_geometry.hpp). In 2D the disks
// touch as spheres of the same radii would (as LAMMPS's 2D granular styles do). Like eq. (8)'s
// spring the contact ends when δ returns to zero, not when f_n does.
// Hertz, J. reine angew. Math. 92, 156 (1882); Johnson, "Contact Mechanics" (1985), sec. 4.2.
#include <cmath>
#include <numbers>

#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct NormalHertzMaterial {
  static constexpr NormalLaw id = NormalLaw::hertz_material;
  static constexpr const char* name = "hertz_material";
  static constexpr bool needs_effective_radius = true;
  static constexpr bool needs_effective_mass = true;

  // (4/3) E*: f_n = stiffness(c) a δ for the elastic part.
  static inline double stiffness(const ContactParams& c) {
    const double nu = c.hertz.poisson_ratio;
    return (4.0 / 3.0) * c.hertz.youngs_modulus / (2.0 * (1.0 - nu * nu));
  }
  // The contact radius a = sqrt(R* δ); 0 where the disks do not touch (the select keeps the
  // branch-free loops free of a NaN from a negative δ; a select, not std::fmax, which gcc does
  // not vectorise without -ffast-math).
  static inline double contact_radius(const ContactGeometry& g) {
    return std::sqrt((g.overlap > 0.0 ? g.overlap : 0.0) * g.r_eff);
  }
  static inline double force(const ContactParams& c, const ContactGeometry& g) {
    const double a = contact_radius(g);
    return stiffness(c) * a * g.overlap - c.hertz.damping * g.m_eff * a * g.normal_velocity;
  }
  // ∫ f_n dδ of the elastic part: (2/5) (4/3) E* sqrt(R*) δ^{5/2} = (2/5) stiffness a δ².
  static inline double elastic_energy(const ContactParams& c, const ContactGeometry& g) {
    const double a = contact_radius(g);
    return 0.4 * stiffness(c) * a * g.overlap * g.overlap;
  }

  // Closed forms of the undamped head-on collision at closing speed v (Johnson 1985, sec.
  // 11.1): energy ½ m* v² = (2/5) k sqrt(R*) δ_max^{5/2}, k = (4/3) E*, and the contact lasts
  // t_c = (δ_max / v) · 2 ∫₀¹ dx / sqrt(1 − x^{5/2}) = (δ_max / v) (4/5) B(2/5, 1/2)
  // = 2.94320… δ_max / v.
  static inline double elastic_max_overlap(const ContactParams& c, double r_eff, double m_eff, double v) {
    return std::pow(5.0 * m_eff * v * v / (4.0 * stiffness(c) * std::sqrt(r_eff)), 0.4);
  }
  static inline double elastic_contact_time(const ContactParams& c, double r_eff, double m_eff, double v) {
    const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);  // B(2/5, 1/2)
    return 0.8 * beta * elastic_max_overlap(c, r_eff, m_eff, v) / v;
  }
  // The stiffness of the linearised contact at overlap δ, df_n/dδ = (3/2) k sqrt(R* δ) = 2 E* a
  // (stability.cpp: the time-step limit).
  static inline double tangent_stiffness(const ContactParams& c, double r_eff, double overlap) {
    return 1.5 * stiffness(c) * std::sqrt(r_eff * overlap);
  }
  // Its time-step limit's data (stability.hpp): the tangent stiffness 2 E* a and the dashpot
  // η_n0 m* a at this overlap — both grow as sqrt(δ), so the limit depends on how hard the
  // contact is pressed.
  static inline LinearisedLaw linearised(const ContactParams& c, const ContactGeometry& g) {
    const double a = contact_radius(g);
    return {1.5 * stiffness(c) * a, c.hertz.damping * g.m_eff * a};
  }
  // The overlap at which the elastic part carries `force`: k sqrt(R*) δ^{3/2} = f.
  static inline double overlap_at_force(const ContactParams& c, double r_eff, double force) {
    return std::pow(force / (stiffness(c) * std::sqrt(r_eff)), 2.0 / 3.0);
  }
};

}  // namespace dilatancy
