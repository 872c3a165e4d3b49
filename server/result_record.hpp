#pragma once
// A stored result as the store reads it back for the result routes: the row of
// GET /api/results, and for the CSV where it came from. records_json.hpp makes their JSON.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dilatancy::service {

struct ResultRecord {
  std::int64_t job_id = 0, sweep_id = 0;
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  std::optional<double> delta_phi, delta_phi_err, phi0, storage_modulus, loss_modulus;
  std::string engine_version;
  double finished_at = 0;
};

// The preset of the sweep a result row belongs to ("standard" when it named none) and the
// result's provenance.
struct ResultOrigin {
  std::string preset, git_commit, build_type, host, worker_id;
  double started_at = 0, wall_time_s = 0;
};

// A page of results, and how many the filter matches in all.
struct ResultPage {
  std::vector<ResultRecord> results;
  std::int64_t total = 0;
};

}  // namespace dilatancy::service
