#include "dilatancy/cost_model.hpp"

#include <algorithm>
#include <string_view>

#include "dilatancy/presets.hpp"

namespace dilatancy {

namespace {

// Pressure, γ, μ and the seed change what a run measures, hardly what it costs (μ = 0 aside,
// handled by the caller): every other parameter decides the steps and their price.
bool same_cost_parameters(const ProtocolParams& a, const ProtocolParams& b) {
  for (const ParamSpec& s : protocol_param_specs()) {
    const std::string_view key = s.key;
    if (key == "pressure" || key == "gamma" || key == "mu" || key == "seed") continue;
    if (s.get(a) != s.get(b)) return false;
  }
  return true;
}

}  // namespace

CostEstimate model_cost(const ProtocolParams& p) {
  CostEstimate c;
  const double relax = std::min<double>(static_cast<double>(p.relax_max_steps),
                                        std::max<double>(kRelaxationStepsEstimate, static_cast<double>(p.relax_min_steps)));
  // The cycles run also at γ = 0 (the drive is then absent, the clock is not).
  const double shear = (p.transient_cycles + p.measured_cycles) / (p.frequency * p.dt);
  c.steps = 1.25 * static_cast<double>(p.growth_steps) + relax + shear;
  c.particle_steps = p.n * c.steps;
  const double ns = p.mu > 0 ? kNsPerParticleStepFrictional : kNsPerParticleStepFrictionless;
  c.seconds = c.particle_steps * ns * 1e-9;
  return c;
}

CostEstimate estimate_cost(const ProtocolParams& p) {
  CostEstimate c = model_cost(p);
  if (!(p.mu > 0)) return c;
  for (const Preset& preset : presets()) {
    if (!(preset.seconds_per_job > 0)) continue;
    if (!same_cost_parameters(p, preset_params(preset.name))) continue;
    c.seconds = preset.seconds_per_job;
    c.measured = true;
    break;
  }
  return c;
}

}  // namespace dilatancy
