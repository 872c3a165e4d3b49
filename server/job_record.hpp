#pragma once
// A job as the store reads it back (Optuna's FrozenTrial): plain values, the JSON texts it
// keeps (parameters, progress, result) as stored. records_json.hpp makes the API's JSON of them.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "job_state.hpp"

namespace dilatancy::service {

struct JobRecord {
  std::int64_t id = 0, sweep_id = 0;
  JobState state = JobState::queued;
  std::string params_json, identity;
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  std::int64_t attempts = 0, max_attempts = 0;
  std::optional<std::string> worker_id;      // the latest claim's worker
  std::optional<std::string> progress_json;  // the latest heartbeat's progress
  std::optional<std::string> error;          // why the latest attempt failed
  bool reused = false;                       // linked to a result another job computed
  double created_at = 0;
  std::optional<double> started_at, finished_at;
  std::optional<std::int64_t> result_id;
  std::optional<std::string> host, slurm_job;  // of the latest claim
  std::optional<double> estimated_s;           // seconds on one core (dilatancy::estimate_cost)
};

// Who computed a result, where, and what it cost.
struct ResultProvenance {
  std::string engine_version, git_commit, build_type;
  std::int64_t seed = 0;
  std::string host, worker_id;
  double started_at = 0, finished_at = 0, wall_time_s = 0;
  std::int64_t computed_by_job = 0;
  std::optional<std::string> slurm_job;  // the pilot that computed it
  std::optional<double> cpu_time_s;      // older workers sent none
};

// A job with the result it is linked to, when it is (GET /api/jobs/{id}).
struct JobWithResult {
  JobRecord job;
  std::optional<std::string> result_json;  // the engine's whole result
  std::optional<ResultProvenance> provenance;
};

// A page of a sweep's jobs, and how many the filter matches in all.
struct JobPage {
  std::vector<JobRecord> jobs;
  std::int64_t total = 0;
};

// What the event stream says of a job that changed.
struct JobEventRecord {
  std::int64_t id = 0, sweep_id = 0;
  JobState state = JobState::queued;
  std::optional<std::string> progress_json, host, slurm_job;
};

}  // namespace dilatancy::service
