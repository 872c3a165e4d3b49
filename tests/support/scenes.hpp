#pragma once
// Small scenes the engine tests share.
#include <dilatancy/engine.hpp>

namespace dilatancy::testing {

// Two disks approaching head-on along x at relative speed 2·speed, `gap` apart, in a large
// periodic box, frictionless.
Scene head_on_pair(double diameter, double dt, double gap = 0.1, double speed = 0.05);

// A flat floor: one bottom wall disk so large (lx = its diameter) that a unit disk on it sees
// a plane; the top wall far above. The floor's surface is at y = 0.
Scene disk_on_floor(double mu, double gravity, double dt);

// A random dense packing of `n` disks (the four sizes) in a fully periodic square box at area
// fraction `phi`, with random velocities of scale `speed`; no walls.
Scene periodic_packing(int n, double phi, double speed, double mu, std::uint64_t seed);

// The paper's protocol, shortened for tests: fast growth, one shear cycle of 2000 steps
// (Ω/2π = 0.01), 10 samples, P̂ = 2e-3.
ProtocolParams one_fast_cycle(int n, double mu, double gamma);

// The protocol's 400-disk packing sheared at γ0,eff = 0.1 for one fast cycle (Ω/2π = 0.01, 4
// samples), the packing the pair-loop tests compare loops on.
ProtocolParams sheared_walled_params(double mu, int slip_rule = 0);

// Advances one step and returns what the pair loop saw in it.
ContactObservation step_once(SceneSetup& s);

}  // namespace dilatancy::testing
