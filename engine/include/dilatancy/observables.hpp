#pragma once
// Quantities measured from a state: the paper's area fraction (eq. (10) with the wall term),
// energies, momentum and the health checks.
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

// Sums over the steps of a chunk, for time averages of the wall readings.
struct StepSums {
  long long steps = 0;
  double pressure_top = 0, pressure_bottom = 0;  // P_w^±, outward force per length L0
  double shear_stress = 0;  // (−F_x^top + F_x^bottom)/(2 L0): stress the walls exert
  void clear() { *this = StepSums{}; }
};

// Read during one step of the pair loop (the last step of a chunk).
struct ContactObservation {
  long long contacts = 0;       // touching pairs, bulk–bulk and bulk–wall
  long long bulk_contacts = 0;  // bulk–bulk only
  long long sliding = 0;        // contacts at the Coulomb limit
  double elastic_energy = 0;    // Σ ½ kn δ² + ½ kt ξ²
  double max_overlap = 0;       // largest δ / d_ij
  double max_coulomb_excess = 0;  // largest |f_t| − μ|f_n| (≤ 0 up to round-off)
};

// φ = (Σ π d_i² + N_w π d0²) / (4 L_x L_y), eq. (10) of the paper, L_y = y_top − y_bottom.
// Without walls it is the plain area fraction of the periodic box.
double area_fraction(const State& s);

double kinetic_energy(const State& s);     // translational + rotational, bulk disks
double translational_kinetic_energy(const State& s);
double bulk_momentum_x(const State& s);    // Σ m v_x over the bulk disks
double bulk_momentum_y(const State& s);

// Finite positions, velocities, forces, spins of every bulk disk, and every disk between the
// walls; throws UnstableRun otherwise.
void check_finite(const State& s);

// Energy blow-up: the kinetic energy of a disk (or a wall) past the energy at which one step of
// length dt moves it more than half the Verlet skin, ½ m (skin / 2dt)². Beyond it the pair list
// and the contact law no longer see its collisions (it can pass through a neighbour between two
// steps), so the numbers mean nothing; a linear instability crosses it within a few hundred
// steps of its onset. Throws UnstableRun naming the disk, its energy and the bound.
void check_kinetic_energy(const State& s, double dt);

}  // namespace dilatancy
