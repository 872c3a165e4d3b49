#pragma once
// The planner's answers as JSON (refinement.hpp): a curve's features as
// GET /api/sweeps/{id}/refinement's "curves" lists them, and a plan as dilatancy-refine prints it.
#include <nlohmann/json.hpp>

#include "refinement.hpp"

namespace dilatancy::service {

// {"pressure", "mu", "points", "gamma_c" (the bracket's geometric mean, or null),
//  "gamma_c_bracket", "gamma_c_resolved", "gamma_c_note", "peak_gamma", "peak_bracket",
//  "delta_phi_max", "delta_phi_max_se", "peak_resolved", "peak_note"}
nlohmann::json to_json(const CurveFeatures& c);

// {"outcome", "reason", "estimated_cpu_s", "jobs",
//  "decisions": [{"kind", "pressure", "mu", "gamma", "seeds", "control_seeds", "jobs", "reason"}]}
nlohmann::json to_json(const Plan& plan);

}  // namespace dilatancy::service
