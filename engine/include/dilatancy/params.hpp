#pragma once
// Parameters of the paper's protocol (section 2), with their defaults and allowed ranges.
// The keys are the JSON keys and the CLI flag names (`--pressure 2e-3`), and every door into
// the engine validates through `validate` once, up front.
#include <span>
#include <string>
#include <string_view>

#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

struct ProtocolParams {
  int n = 4000;                  // bulk disks, a multiple of 4 (N/4 of each diameter)
  double pressure = 2e-3;        // P̂ = P/kn
  double gamma = 1e-2;           // γ0,eff = 2A/L0; 0 runs without the drive
  double frequency = 1e-4;       // Ω/2π in units of sqrt(kn/m0)
  double mu = 1.0;               // Coulomb friction coefficient
  double dt = 0.05;              // time step in units of sqrt(m0/kn)
  int transient_cycles = 10;     // N_ini
  int measured_cycles = 10;      // N_meas
  double phi_ini = 0.82;         // area fraction reached by growth
  long long seed = 1;
  double skin = 0.15;            // Verlet skin, in d0
  int samples_per_cycle = 100;   // series resolution during shear
  long long growth_steps = 20000;
  long long relax_max_steps = 2000000;
  double max_overlap = 0.25;     // δ/d_ij beyond this stops the run as unstable (issue 6)
  // Readings of section 2 where the paper is silent (issue 14): friction during the growth
  // and during the relaxation under P (1 = the contact's μ, 0 = frictionless), and a floor
  // on the relaxation's length.
  int growth_friction = 0;
  int relax_friction = 1;
  long long relax_min_steps = 0;
  // What φ_ini measures (issue 29; docs/reproducing.md "Reproducing the paper"), so the box height L_y for a
  // given φ_ini: 0 = eq. (10) as φ is measured, (bulk + N_w wall disks' area) / (L0 L_y); 1 = the
  // bulk disks alone over L0 L_y; 2 = the bulk disks over the strip they can reach between the
  // walls' inner edges, L0 (L_y − d0) (the same bulk density at every N).
  int phi_ini_region = 0;
  // The velocity the dashpots see (StepSettings::extrapolate_velocity): 0 = u = v + (Δt/2) a at
  // the time of the positions; 1 = the stored v, the plain symplectic Euler step.
  int damping_velocity = 0;
  // The tangential force on sliding (eq. (9)): 0 = the spring reset to the Coulomb limit
  // (TangentialCundallStrack, Luding 2008); 1 = the force capped, the spring kept
  // (TangentialCoulombCapped, eq. (9) literally).
  int slip_rule = 0;
  // How P is applied (issue 29): 0 = in full from the relaxation's first step (a sudden step);
  // K > 0 = rising linearly from 0 to P̂ over the relaxation's first K steps, then held. The
  // relaxation does not end before the ramp does.
  long long pressure_ramp_steps = 0;
  // ξ_d of eq. (2), the walls' damping, in units of sqrt(m0 kn): the paper's ξ_d = ξ_n = 1 by
  // default; another reading of a wall of N_w disks damps each like a contact, ξ_d = N_w ξ_n.
  double wall_damping = 1.0;
  // The contact law (issue 30; laws.hpp, docs/model.md "Contact laws"): 0 = linear_dashpot,
  // eq. (8)'s spring with eq. (9)'s friction (the slip rule above); 1 = hertz_material, Hertz's
  // spring with Mindlin's friction as LAMMPS pair granular's `hertz/material` + `mindlin`, with
  // the coefficients below (read by it alone; slip_rule 1 is refused with it).
  int normal_law = 0;
  double youngs_modulus = HertzParams{}.youngs_modulus;  // E, in kn/d0
  double poisson_ratio = HertzParams{}.poisson_ratio;    // ν
  double hertz_damping = HertzParams{}.damping;          // η_n0, in 1/(d0 sqrt(m0/kn))
  double hertz_x_gamma = HertzParams{}.x_gamma;          // x_γ, the tangential damping's ratio
};

struct ParamSpec {
  const char* key;
  const char* description;
  double min, max;      // allowed range, inclusive unless min_exclusive
  bool min_exclusive;
  bool integer;
  double (*get)(const ProtocolParams&);
  void (*set)(ProtocolParams&, double);
  // A parameter that names one of a list (normal_law): the names, in the order of their
  // values 0, 1, …; given by name or by value, stored as the value. Empty for a number.
  std::span<const char* const> choices = {};
};

std::span<const ParamSpec> protocol_param_specs();
const ParamSpec* find_param(std::string_view key);

// Sets one parameter by key; throws InvalidParameter for an unknown key, a non-finite value,
// a fraction where an integer is needed, or a value outside the range.
void set_param(ProtocolParams& p, std::string_view key, double value);

// The value of a choice given by its name ("hertz_material" → 1); throws InvalidParameter
// naming spec.key and the allowed names when the name is none of them or spec has no choices.
double choice_value(const ParamSpec& spec, std::string_view name);
// A value given as text (a CLI flag, a query): a choice's name or a number.
double param_value_from_text(const ParamSpec& spec, std::string_view text);

// The contact the protocol runs (its laws and coefficients) for these parameters, μ included.
ContactParams protocol_contact(const ProtocolParams& p);

// Checks every range and the constraints between fields (dt below the stability limit, enough
// steps per cycle for the requested samples). Throws InvalidParameter naming the field.
void validate(const ProtocolParams& p);

std::string format_range(const ParamSpec& spec);  // "[2e-05, 0.1]"

}  // namespace dilatancy
