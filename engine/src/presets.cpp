#include "dilatancy/presets.hpp"

#include <string>

#include "dilatancy/errors.hpp"

namespace dilatancy {

namespace {

// Costs on one core of the development machine (~15 ns per particle-step at μ = 1).
const std::vector<Preset> kPresets{
    {"draft",
     "seconds per job, for demos and tests: N = 400, fast cycles (Omega/2pi = 2e-3), 2 + 3 cycles",
     {{"n", 400},
      {"frequency", 2e-3},
      {"transient_cycles", 2},
      {"measured_cycles", 3},
      {"samples_per_cycle", 20},
      {"growth_steps", 5000}}},
    {"standard",
     "about a minute per job: N = 2000, Omega/2pi = 2e-4, 5 + 5 cycles",
     {{"n", 2000},
      {"frequency", 2e-4},
      {"transient_cycles", 5},
      {"measured_cycles", 5},
      {"samples_per_cycle", 50}}},
    {"paper",
     "the paper's settings (section 2): N = 4000, Omega/2pi = 1e-4, dt = 0.05, 10 + 10 cycles",
     {{"n", 4000},
      {"frequency", 1e-4},
      {"dt", 0.05},
      {"transient_cycles", 10},
      {"measured_cycles", 10},
      {"phi_ini", 0.82}}},
};

}  // namespace

std::span<const Preset> presets() { return kPresets; }

const Preset* find_preset(std::string_view name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return &p;
  return nullptr;
}

ProtocolParams preset_params(std::string_view name) {
  const Preset* preset = find_preset(name);
  if (!preset) {
    std::string known;
    for (const Preset& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.name);
    throw InvalidParameter("preset", "unknown preset \"" + std::string(name) + "\"; known: " + known);
  }
  ProtocolParams params;
  for (const auto& [key, value] : preset->values) set_param(params, key, value);
  return params;
}

}  // namespace dilatancy
