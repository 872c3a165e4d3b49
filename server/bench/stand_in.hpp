#pragma once
// What a stand-in worker reports (the service and load benches): a result with every measured
// field of the table (dilatancy/result_fields.hpp) and a provenance the server accepts, so that
// the benches time the service's bookkeeping, not the physics.
#include <nlohmann/json.hpp>

#include "dilatancy/result_fields.hpp"
#include "dilatancy/version.hpp"

namespace dilatancy::bench {

inline nlohmann::json stand_in_result(double delta_phi = 1e-3) {
  nlohmann::json out = {{"kind", "stand-in"}};
  for (const ResultField& f : kResultFields) out[f.name] = 1e-4;  // any finite value
  out["delta_phi"] = delta_phi;
  return out;
}

inline nlohmann::json stand_in_provenance() {
  return {{"host", "bench"},
          {"started_at", 0.0},
          {"finished_at", 0.0},
          {"wall_time_s", 0.0},
          {"engine", {{"version", build_info().version}, {"git_commit", "bench"}, {"build_type", "bench"}}}};
}

}  // namespace dilatancy::bench
