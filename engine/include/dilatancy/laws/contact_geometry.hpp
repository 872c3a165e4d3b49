#pragma once
// What a contact law sees of a touching pair (as LAMMPS GRANULAR's sub-models see the contact's
// geometry): the overlap and the normal velocity always; the effective radius and mass only
// where one of the contact's laws declares it needs them (needs_effective_radius,
// needs_effective_mass), so a law that does not, the linear spring-dashpot, costs nothing for
// them and keeps its bits.
namespace dilatancy {

struct ContactGeometry {
  double overlap;          // δ = r_a + r_b − r (> 0 while touching)
  double normal_velocity;  // (u_a − u_b)·n, n from b to a: negative while approaching
  double r_eff;            // R* = r_a r_b / (r_a + r_b), where needed (else 0)
  double m_eff;            // m* = 1/(1/m_a + 1/m_b), a wall disk infinitely heavy, where needed (else 0)
};

// A law linearised about a geometry: the stiffness and the dashpot of the one-dimensional mode
// it gives the contact there (stability.cpp turns these into the time-step limit). A linear
// spring is the same everywhere; Hertz's stiffens as the overlap grows.
struct LinearisedLaw {
  double stiffness;  // d f / d (displacement), along the slot's direction
  double damping;    // the dashpot's coefficient
};

}  // namespace dilatancy
