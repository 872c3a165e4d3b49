#pragma once
// What a protocol run costs before it runs: its steps and its seconds on one core. Shared by the
// sweep service (a job's estimated seconds: ETAs, pilots that must not claim a job they cannot
// finish) and the page's estimate. The accuracy–cost study (issue 7, scripts/study.sh)
// calibrates it; where a preset has a measured cost and the job's cost-relevant parameters equal
// the preset's, the measured figure wins over the model.
#include "dilatancy/params.hpp"

namespace dilatancy {

struct CostEstimate {
  double steps = 0;           // growth (1.25 × growth_steps) + relaxation + shear
  double particle_steps = 0;  // n × steps
  double seconds = 0;         // CPU seconds on one core of the reference machine
  bool measured = false;      // true when `seconds` is a preset's measured cost
};

// CPU ns per *estimated* particle-step (particle_steps below) on one core of the development
// machine. They fold in what the step count leaves out (the relaxation's real length,
// neighbour-list rebuilds, sampling). Frictional: fitted by the accuracy–cost study (docs/presets.md,
// "Presets"; its 128 jobs at μ = 1 and 0.01): the cost-weighted Σ CPU / Σ particle-steps, 16.95
// (the median over jobs is 12.1: small jobs cost less per step; a paper-sized job 20), then
// scaled by the speed-up of issue 3's pair loop as measured on the presets' twelve jobs
// (Σ CPU 278.7 s against the study's 382.6 s: × 0.728): 12.3, rounded to 12.5. The re-measured
// paper and standard jobs cost 14.4 and 13.9 ns per estimated particle-step, so a large job may
// take ~15 % more than the model says; the ETA corrects itself from a sweep's own results.
// Frictionless: not in the study; the benchmark's ratio μ = 0 / μ = 1 (about 0.9; docs/performance.md,
// "Speed").
inline constexpr double kNsPerParticleStepFrictional = 12.5;
inline constexpr double kNsPerParticleStepFrictionless = 11.0;
// The relaxation under P runs windows of 1e4 steps until two agree; the protocol's own progress
// estimate expects 20 windows (protocol_run.cpp), capped by relax_max_steps.
inline constexpr double kRelaxationStepsEstimate = 2e5;

// The model alone: steps × n × ns per particle-step.
CostEstimate model_cost(const ProtocolParams& p);

// The model, or a preset's measured CPU seconds per job where every parameter but pressure,
// gamma, mu and seed equals that preset's and the job has friction (presets were measured at
// μ > 0; frictionless runs are cheaper and keep the model).
CostEstimate estimate_cost(const ProtocolParams& p);

}  // namespace dilatancy
