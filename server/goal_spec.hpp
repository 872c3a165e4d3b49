#pragma once
// A sweep's goal (issue 18, API.md "Adaptive sweeps"): what "good enough" means, so that the
// server refines the sweep itself (refinement.hpp) instead of the user guessing a grid:
//   {"delta_phi_error": 2e-4, "gamma_resolution": 1.26, "budget_cpu_s": 20000,
//    "max_seeds": 12, "z": 2, "max_rounds": 20}
// Errors name the field ("goal.gamma_resolution") and its allowed range.
#include <optional>

#include <nlohmann/json.hpp>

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

// Reads body["goal"]; throws InvalidParameter naming "goal.KEY".
Goal parse_goal(const nlohmann::json& goal);
nlohmann::json to_json(const Goal& goal);  // every key; null where unset

}  // namespace dilatancy::service
