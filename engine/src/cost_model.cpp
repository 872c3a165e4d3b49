#include "dilatancy/cost_model.hpp"

#include <algorithm>

namespace dilatancy {

CostEstimate estimate_cost(const ProtocolParams& p) {
  CostEstimate c;
  const double relax = std::min<double>(static_cast<double>(p.relax_max_steps), kRelaxationStepsEstimate);
  // The cycles run also at γ = 0 (the drive is then absent, the clock is not).
  const double shear = (p.transient_cycles + p.measured_cycles) / (p.frequency * p.dt);
  c.steps = 1.25 * static_cast<double>(p.growth_steps) + relax + shear;
  c.particle_steps = p.n * c.steps;
  const double ns = p.mu > 0 ? kNsPerParticleStepFrictional : kNsPerParticleStepFrictionless;
  c.seconds = c.particle_steps * ns * 1e-9;
  return c;
}

}  // namespace dilatancy
