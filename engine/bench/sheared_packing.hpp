#pragma once
// The microbenchmarks' workload (dilatancy-microbench, dilatancy-pair-loop-bench): the dense
// sheared N = 4000 packing of dilatancy-bench, prepared once per μ and kept, with the drive
// switched to the paper's Ω/2π = 1e-4 for the timed steps.
#include <map>
#include <numbers>

#include "dilatancy/protocol.hpp"

namespace dilatancy::bench {

struct Prepared {
  State state;
  EffectSet effects;
  StepSettings settings;
};

inline const Prepared& sheared_packing(double mu) {
  static std::map<double, Prepared> cache;
  auto it = cache.find(mu);
  if (it != cache.end()) return it->second;
  ProtocolParams p;
  p.n = 4000;
  p.mu = mu;
  p.gamma = 0.1;
  p.frequency = 1e-2;
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  p.growth_steps = 4000;
  p.samples_per_cycle = 4;
  p.relax_max_steps = 100000;
  ProtocolResult r = run_protocol(p);
  r.final_settings.drive.omega = 2 * std::numbers::pi * 1e-4;
  return cache.emplace(mu, Prepared{std::move(r.final_state), r.shear_effects, r.final_settings})
      .first->second;
}

}  // namespace dilatancy::bench
