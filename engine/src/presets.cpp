#include "dilatancy/presets.hpp"

#include <string>

#include "dilatancy/errors.hpp"

namespace dilatancy {

namespace {

// measured_error: the accuracy–cost study (scripts/study.sh on examples/study.json, docs/presets.md
// "Presets"), on the project's shared 2-core development VM: each preset run at P̂ = 2e-4,
// γ0,eff = 1e-3 and 1e-1, μ = 1 and 0.01 (seed 1). Error: the largest over the four of
// |δφ − δφ(paper)|; for paper, the largest standard error of its own δφ (no run of the study is
// more accurate in every knob, so its systematic error is not measured).
// seconds_per_job: the mean CPU time over the same four jobs, re-measured after the pair loop
// of issue 3 (`dilatancy-run --preset NAME --pressure 2e-4 --gamma G --mu M`, two jobs at a
// time on the 2 cores; docs/presets.md "Presets"). The study's figures, with the older engine on a
// busier machine, were 0.70, 44.9 and 337 s.
const std::vector<Preset> kPresets{
    {"draft",
     "0.7 CPU seconds per job, for demos and tests only: N = 400, fast cycles (Omega/2pi = 2e-3), 2 + 3 cycles; "
     "measured error of dphi up to 0.025 (the wrong sign at gamma0,eff = 0.1)",
     {{"n", 400},
      {"frequency", 2e-3},
      {"transient_cycles", 2},
      {"measured_cycles", 3},
      {"samples_per_cycle", 20},
      {"growth_steps", 5000}},
     0.74,
     0.025,
     "largest |dphi - dphi(paper)| over the study's 4 reference points (significant at all 4)"},
    {"standard",
     "34 CPU s a job: N = 2000, Omega/2pi = 2e-4, 5 + 5 cycles; measured error of dphi up to 0.0032",
     {{"n", 2000},
      {"frequency", 2e-4},
      {"transient_cycles", 5},
      {"measured_cycles", 5},
      {"samples_per_cycle", 50}},
     34.1,
     0.0032,
     "largest |dphi - dphi(paper)| over the study's 4 reference points (significant at 3 of 4)"},
    {"paper",
     "the paper's settings (section 2): N = 4000, Omega/2pi = 1e-4, dt = 0.05, 10 + 10 cycles; 244 CPU s a job",
     {{"n", 4000},
      {"frequency", 1e-4},
      {"dt", 0.05},
      {"transient_cycles", 10},
      {"measured_cycles", 10},
      {"phi_ini", 0.82}},
     243.9,
     3.2e-4,
     "largest standard error of its own dphi over the study's 4 reference points; the reference of the "
     "others, its systematic error is not measured"},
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
    std::vector<std::string_view> names;
    for (const Preset& p : kPresets) names.push_back(p.name);
    throw InvalidParameter("preset", "unknown preset \"" + std::string(name) + "\"; " + known_names(names));
  }
  ProtocolParams params;
  for (const auto& [key, value] : preset->values) set_param(params, key, value);
  return params;
}

}  // namespace dilatancy
