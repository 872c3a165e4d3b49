#pragma once
// Values of the drivers a run may switch on. Which of them run is decided once per run
// (effects.hpp); these are only their numbers.
namespace dilatancy {

struct DriveParams {
  double pressure = 0.0;    // P̂ = P/kn, applied to both walls (eq. (2) of the paper)
  double amplitude = 0.0;   // A: wall displacement amplitude, γ0,eff = 2A/L0 (eq. (1))
  double omega = 0.0;       // Ω, angular frequency of the oscillation
  double time_origin = 0.0; // the oscillation's phase is Ω (t − time_origin)
  double gravity_x = 0.0, gravity_y = 0.0;  // constant body acceleration on the bulk disks
};

}  // namespace dilatancy
