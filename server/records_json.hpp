#pragma once
// The API's JSON of the store's records (API.md): the one place a record becomes a response
// body or an event, so a field is spelled once.
#include <cstdint>
#include <optional>

#include <nlohmann/json.hpp>

#include "job_record.hpp"
#include "result_record.hpp"
#include "store.hpp"
#include "sweep_status.hpp"

namespace dilatancy::service {

nlohmann::json to_json(const SweepSummary& s);   // the sweep summary
// {"id", "state", "counts", "progress", "eta_s"}, and "refinement" {"round", "state", "outcome"}
// for a sweep with a goal.
nlohmann::json sweep_event_json(const SweepSummary& s);
// {"round", "state": "refining" | "stopped", "outcome", "reason", "spent_cpu_s", "budget_cpu_s"}
nlohmann::json refinement_status_json(const RefinementStatus& r);

nlohmann::json to_json(const JobRecord& j);      // a job without its result
// A job with "result", "provenance" (null when it has none) and "checkpoint" (null for none).
nlohmann::json to_json(const JobWithResult& j, const std::optional<CheckpointRow>& checkpoint);
nlohmann::json to_json(const JobPage& page, int limit, int offset);  // {"jobs", "total", "limit", "offset"}
nlohmann::json to_json(const JobEventRecord& e);  // {"id", "sweep_id", "state", "progress", "host", "slurm_job"}
// Where a worker fetches the job's checkpoint, and what it holds.
nlohmann::json checkpoint_json(std::int64_t job, const CheckpointRow& c);

nlohmann::json to_json(const ResultRecord& r);   // a row of GET /api/results
// GET /api/result-fields: the table of measured fields (dilatancy/result_fields.hpp).
nlohmann::json result_fields_json();
nlohmann::json to_json(const ResultOrigin& o);   // {"preset", "git_commit", ..., "wall_time_s"}
// {"results", "total", "limit", "offset", "next_offset": null on the last page}
nlohmann::json to_json(const ResultPage& page, int limit, int offset);

}  // namespace dilatancy::service
