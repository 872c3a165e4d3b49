#pragma once
// Stability limit of the time step for the stiffest contact.
//
// For one contact mode of reduced mass m, stiffness k and damping ξ (ω0² = k/m, β = ξ/2m),
// symplectic Euler's amplification matrix has trace 2 − ω0²Δt² − 2βΔt and determinant 1 − 2βΔt;
// the Jury conditions give stability iff ω0²Δt² + 4βΔt < 4, that is
//   Δt < 2 (sqrt(β² + ω0²) − β) / ω0²     (→ 2/ω0 without damping).
// Modes checked: the normal mode of the smallest pair (m = m_eff) and, with friction, its
// sticking tangential mode, whose inverse mass includes the rotations: 1/m = 3 (1/m_i + 1/m_j)
// for disks with I = m d²/8. A disk against a rigid wall disk is softer (one inverse mass).
// This is a two-body bound; a disk with many contacts is stiffer, so a margin is prudent.
#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

double mode_dt_limit(double stiffness, double damping, double reduced_mass);

// d_min: the smallest diameter (masses ∝ d², m0 = 1 at d0 = 1).
double stable_dt_limit(const ContactParams& c, double d_min, bool friction);

}  // namespace dilatancy
