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
//
// Each law states its stiffness and dashpot about a geometry (`linearised`, laws.hpp): eq. (8)'s
// spring is the same at every overlap, Hertz's (normal_hertz_material.hpp) stiffens as sqrt(δ),
// so its limits are taken at an overlap the caller names — the largest the run can reach.
#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

// Normal mode of reduced mass m: largest stable Δt.
double normal_mode_dt_limit(double stiffness, double damping, double reduced_mass);

// Sticking tangential mode of a pair with effective mass m_eff (rotation included as above).
double tangential_mode_dt_limit(double stiffness, double damping, double m_eff);

// d_min: the smallest diameter (masses ∝ d², m0 = 1 at d0 = 1); the d_min–d_min pair, its
// laws linearised at `overlap` (immaterial for the linear spring). Throws InvalidParameter
// ("normal_law") for a pair of laws that laws.hpp's Contacts does not list.
double stable_dt_limit(const ContactParams& c, double d_min, bool friction, double overlap = 0);

// Explicit scenes (a few disks, a floor) are held to kSceneSafety of the pair bound. Past
// about 0.72 of it the overdamped mode's eigenvalue turns negative: the scheme stays stable,
// but an overdamped pair (the 0.7–0.7 pair at ξn = 1) rings instead of creeping — δ rises
// again after its peak, by 0.7 % of the peak at 0.74 × the bound, 23 % at 0.9 ×, where the
// pair parts with restitution 0.02 instead of 0 (16 entry phases, tests/test_hard_cases.cpp).
inline constexpr double kSceneSafety = 0.7;
double scene_dt_limit(const ContactParams& c, double d_min, bool friction, double overlap = 0);

// In a packing the pair bound is not enough: a disk pressed by several neighbours at once is
// a stiffer and more strongly damped mode. Measured (tests/test_hard_cases.cpp, N = 128–400):
// at dt = 0.9 × the pair bound a relaxed packing never settles — it heats itself to kinetic
// energies of 1e-4 per disk with a quarter of its contacts sliding, and nothing blows up, so
// no health check fires. Onsets: 0.110–0.116 frictionless, 0.07–0.08 at μ = 1.
// The bound here is that of the smallest disk (mass d_min²) held by `contacts` neighbours
// acting together as an immobile cage: the pair modes above with stiffness and damping × z and
// the disk's own mass. For z = 4 (isostatic frictionless disks in 2D) it is 0.119 normal and
// 0.0603 tangential; protocol runs stay below kPackingSafety of it: 0.107 without friction
// (onset 0.110), 0.054 with (onset 0.07; the paper's dt = 0.05 is inside).
inline constexpr int kPackingContacts = 4;
inline constexpr double kPackingSafety = 0.9;
double packing_dt_limit(const ContactParams& c, double d_min, bool friction, int contacts = kPackingContacts,
                        double overlap = 0);

// The overlap a protocol run's limit is taken at for a law that stiffens (Hertz): that of the
// d_min–d_min pair carrying kPackingForceFactor × P̂ d0, well above the mean contact force of
// a packing under P̂ (of order P̂ d0 in 2D). Measured: the largest contact force of a Hertz
// packing relaxed under P̂ is 4.4–5.3 P̂ d0 at P̂ = 2e-5, 2e-4, 2e-3 (tests/test_hertz.cpp,
// HertzPackingStaysBelowItsReferenceOverlap); a fast drive's collisions exceed it briefly.
inline constexpr double kPackingForceFactor = 10;
double packing_reference_overlap(const ContactParams& c, double d_min, double pressure);

// The growth to φ_ini presses disks harder than P̂ does, whatever P̂: its increments (protocol_run.cpp)
// leave overlaps that carry up to 0.03–0.06 kn d0 under the linear spring and 0.03–0.11 under
// Hertz (N = 400, dt = 0.04, growth_steps 20000 and 5000), and a Hertz growth at 0.97 × the
// limit of 10 P̂ d0 alone, dt = 0.17 at P̂ = 2e-5, blows up. A protocol run with a law that
// stiffens is therefore also held to the growth's bound: the packing bound (with the growth's
// friction) at the overlap of the d_min pair carrying kGrowthForce.
inline constexpr double kGrowthForce = 0.05;

}  // namespace dilatancy
