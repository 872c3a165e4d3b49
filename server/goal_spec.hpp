#pragma once
// A sweep's goal (issue 18, API.md "Adaptive sweeps"): what "good enough" means, so that the
// server refines the sweep itself (refinement.hpp) instead of the user guessing a grid:
//   {"delta_phi_error": 2e-4, "gamma_resolution": 1.26, "budget_cpu_s": 20000,
//    "max_seeds": 12, "z": 2, "max_rounds": 20}
// Errors name the field ("goal.gamma_resolution") and its allowed range.
#include <nlohmann/json.hpp>

#include "goal.hpp"

namespace dilatancy::service {

// Reads body["goal"]; throws InvalidParameter naming "goal.KEY".
Goal parse_goal(const nlohmann::json& goal);
nlohmann::json to_json(const Goal& goal);  // every key; null where unset

}  // namespace dilatancy::service
