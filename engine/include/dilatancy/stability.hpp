#pragma once
// Stability limit of the time step for the stiffest contact, for the scheme the stepper
// actually runs (stepper.hpp): symplectic Euler, with the dashpots seeing the translational
// velocity extrapolated to the time of the positions, u = v + (Δt/2) a(t − Δt), and the
// stored spin.
//
// A contact mode is linear, so one step is a matrix acting on (displacement, velocities, the
// previous translational velocity); the limit is the smallest Δt at which its spectral radius
// reaches 1, found by scanning and bisection. Modes checked:
//  * normal: relative displacement along n, inverse mass 1/m_eff, stiffness kn, dashpot ξn;
//  * tangential (sticking, with friction): the spring ξ along t grows by the contact's slip
//    velocity, to which translation contributes with inverse mass 1/m_eff and the two spins
//    with 2/m_eff (R²/I = 2/m for disks with I = m d²/8); stiffness kt, dashpot ξt.
// Undamped, the normal bound is symplectic Euler's 2/ω0. A disk with many contacts is stiffer
// than a pair, so a margin below the bound is prudent.
#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

// Normal mode of reduced mass m: largest stable Δt.
double normal_mode_dt_limit(double stiffness, double damping, double reduced_mass);

// Sticking tangential mode of a pair with effective mass m_eff (rotation included as above).
double tangential_mode_dt_limit(double stiffness, double damping, double m_eff);

// d_min: the smallest diameter (masses ∝ d², m0 = 1 at d0 = 1); the d_min–d_min pair.
double stable_dt_limit(const ContactParams& c, double d_min, bool friction);

}  // namespace dilatancy
