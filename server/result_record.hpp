#pragma once
// A result as the store writes it and reads it back (issue 31: one record for both doors). Its
// measured values follow the one table of result fields (dilatancy/result_fields.hpp); records_json.hpp
// makes its JSON. What the store reads back for a route fills the identity, the point, the
// values, the engine version and the time; the rest is what a worker or an import reports.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dilatancy/result_fields.hpp"

namespace dilatancy::service {

struct ResultRecord {
  std::int64_t job_id = 0, sweep_id = 0;  // as read back: the job it answers and its sweep
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  ResultValues values;  // kResultFields, in order
  std::string engine_version;
  double finished_at = 0;
  // As reported (written, not read back for the result routes):
  std::string result_json;                   // the engine's whole result
  std::optional<std::string> snapshot_json;  // the final configuration (dump_json)
  std::string git_commit, build_type, host, worker_id;
  std::optional<std::string> slurm_job;  // the pilot's Slurm job, when one computed it
  double started_at = 0, wall_time_s = 0;
  std::optional<double> cpu_time_s;  // the engine thread's CPU time; older workers send none

  // A measured value by the table's index (DILATANCY_RESULT_FIELD("delta_phi")).
  const std::optional<double>& operator[](std::size_t field) const { return values[field]; }
  std::optional<double>& operator[](std::size_t field) { return values[field]; }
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
