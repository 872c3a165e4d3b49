#pragma once
// Offline batches (server/API.md, "Offline batches"): the file POST /api/offline/export
// writes, read by `dilatancy-run --batch FILE`, and the results file it writes for
// POST /api/offline/import.
//
//   batch:   {"format": "dilatancy-batch", "version": 1, "export_id", "engine_version",
//             "jobs": [{"job_id", "attempt", "identity", "params": {every ParamSpec key}}],
//             ...other keys the server adds (created_at, lease_expires) are kept, unread}
//   results: {"format": "dilatancy-results", "version": 1, "export_id",
//             "results":  [{"job_id", "attempt", "result": {engine result}, "provenance":
//                           {"host", "started_at", "finished_at", "wall_time_s", "engine"},
//                           "snapshot": {dump_json}}],
//             "failures": [{"job_id", "attempt", "error": {error_json}, "retryable"}]}
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"

namespace dilatancy::json {

struct BatchJob {
  std::int64_t job_id = 0;
  std::int64_t attempt = 0;
  ProtocolParams params;  // validated
};

struct Batch {
  std::int64_t export_id = 0;
  std::string engine_version;
  std::vector<BatchJob> jobs;
};

// Strict: errors are InvalidParameter naming the path ("jobs[2].params.mu", "engine_version").
// A batch for another engine version is refused (its jobs' identities name that version).
Batch batch_from_json(const nlohmann::json& j);

nlohmann::json batch_result_json(const BatchJob& job, const ProtocolResult& r, const std::string& host,
                                 double started_at, double finished_at);
nlohmann::json batch_failure_json(const BatchJob& job, const std::exception& e, bool retryable);
nlohmann::json batch_results_json(std::int64_t export_id, nlohmann::json results, nlohmann::json failures);

}  // namespace dilatancy::json
