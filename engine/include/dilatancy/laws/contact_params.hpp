#pragma once
// Coefficients of the contact laws, in the units d0 = m0 = kn = 1 (see engine.hpp), and which
// law each slot uses (laws.hpp).
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct ContactParams {
  double kn = 1.0;    // normal stiffness: the unit of force per length
  double kt = 0.5;    // tangential stiffness, kt = kn/2 (paper, section 2)
  double xi_n = 1.0;  // normal damping ξ_n = sqrt(m0 kn)
  double xi_t = 1.0;  // tangential damping ξ_t = ξ_n
  double mu = 0.0;    // Coulomb friction coefficient
  NormalLaw normal_law = NormalLaw::linear_dashpot;              // eq. (8)
  TangentialLaw tangential_law = TangentialLaw::cundall_strack;  // eq. (9); none where μ = 0
};

}  // namespace dilatancy
