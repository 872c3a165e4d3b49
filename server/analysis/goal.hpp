#pragma once
// A sweep's goal (issue 18, API.md "Adaptive sweeps"): what "good enough" means, so that the
// planner (refinement.hpp) refines the sweep instead of the user guessing a grid. Read from
// JSON by goal_spec.hpp; plain data here, so that the analysis room needs no JSON reader.
#include <optional>

namespace dilatancy::service {

inline constexpr int kDefaultMaxSeeds = 12;
inline constexpr int kMaxGoalSeeds = 1000;
inline constexpr int kDefaultMaxRounds = 20;
inline constexpr int kMaxGoalRounds = 200;
// Below this factor a midpoint would fall within 4 significant digits of its neighbours.
inline constexpr double kMinGammaResolution = 1.01;

struct Goal {
  // The between-seed standard error of δφ every point must reach (seeds are added until it
  // does, up to max_seeds); none: seeds are not added.
  std::optional<double> delta_phi_error;
  // γ_c and the γ of δφ_max located to within this factor of γ0,eff; none: no γ inserted.
  std::optional<double> gamma_resolution;
  // CPU seconds the sweep may spend on results it computes (reused ones are free).
  std::optional<double> budget_cpu_s;
  int max_seeds = kDefaultMaxSeeds;
  double z = 2.0;  // significance, in between-seed standard errors (the claims checker's)
  int max_rounds = kDefaultMaxRounds;
};

}  // namespace dilatancy::service
