#pragma once
// Coefficients of the contact laws, in the units d0 = m0 = kn = 1 (see engine.hpp), and which
// law each slot uses (laws.hpp).
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

// The Hertz–Mindlin laws' own coefficients (normal_hertz_material.hpp, tangential_mindlin.hpp),
// as LAMMPS pair granular's `hertz/material E η_n0 ν` and `tangential mindlin NULL x_γ μ`: two
// disks of one material. E is a stress, in units of kn/d0 here (so E d0² is a force).
struct HertzParams {
  double youngs_modulus = 50.0;  // E
  double poisson_ratio = 0.3;    // ν
  double damping = 110.0;        // η_n0: the viscoelastic damping f_d = −η_n0 m* a v_n
  double x_gamma = 1.0;          // x_γ: the tangential damping ξ_t = x_γ η_n0 m* a
};

struct ContactParams {
  double kn = 1.0;    // normal stiffness: the unit of force per length
  double kt = 0.5;    // tangential stiffness, kt = kn/2 (paper, section 2)
  double xi_n = 1.0;  // normal damping ξ_n = sqrt(m0 kn)
  double xi_t = 1.0;  // tangential damping ξ_t = ξ_n
  double mu = 0.0;    // Coulomb friction coefficient
  NormalLaw normal_law = NormalLaw::linear_dashpot;              // eq. (8)
  TangentialLaw tangential_law = TangentialLaw::cundall_strack;  // eq. (9); none where μ = 0
  HertzParams hertz;  // read by the Hertz–Mindlin laws only
};

}  // namespace dilatancy
