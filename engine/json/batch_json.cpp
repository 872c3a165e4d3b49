#include "batch_json.hpp"

#include <string>

#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"

namespace dilatancy::json {

namespace {

using Json = nlohmann::json;

std::int64_t whole_number(const Json& j, const char* key, const std::string& at, std::int64_t lo) {
  const std::string field = at + key;
  if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<std::int64_t>() < lo)
    throw InvalidParameter(field, "is required: an integer >= " + std::to_string(lo));
  return j[key].get<std::int64_t>();
}

std::string message_of(const InvalidParameter& e) {
  const std::string what = e.what();
  return what.substr(std::min(what.size(), e.field().size() + 2));
}

}  // namespace

Batch batch_from_json(const Json& j) {
  if (!j.is_object()) throw InvalidParameter("batch", "must be a JSON object (POST /api/offline/export writes one)");
  if (!j.contains("format") || j["format"] != "dilatancy-batch")
    throw InvalidParameter("format", "must be \"dilatancy-batch\"");
  if (whole_number(j, "version", "", 1) != 1) throw InvalidParameter("version", "must be 1");
  Batch b;
  b.export_id = whole_number(j, "export_id", "", 1);
  if (!j.contains("engine_version") || !j["engine_version"].is_string())
    throw InvalidParameter("engine_version", "is required: a string");
  b.engine_version = j["engine_version"].get<std::string>();
  if (b.engine_version != build_info().version)
    throw InvalidParameter("engine_version", "the batch is for engine " + b.engine_version + ", this is engine " +
                                                 build_info().version + "; the results would answer other jobs");
  if (!j.contains("jobs") || !j["jobs"].is_array()) throw InvalidParameter("jobs", "is required: an array");
  const Json& jobs = j["jobs"];
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string at = "jobs[" + std::to_string(i) + "].";
    const Json& job = jobs[i];
    if (!job.is_object()) throw InvalidParameter("jobs[" + std::to_string(i) + "]", "must be an object");
    BatchJob out;
    out.job_id = whole_number(job, "job_id", at, 1);
    out.attempt = whole_number(job, "attempt", at, 1);
    if (!job.contains("params")) throw InvalidParameter(at + "params", "is required: an object of parameters");
    try {
      out.params = protocol_params_from_json(job["params"]);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(e.field() == "protocol" ? at + "params" : at + "params." + e.field(), message_of(e));
    }
    b.jobs.push_back(std::move(out));
  }
  return b;
}

Json batch_result_json(const BatchJob& job, const ProtocolResult& r, const std::string& host, double started_at,
                       double finished_at) {
  return {{"job_id", job.job_id},
          {"attempt", job.attempt},
          {"result", to_json(r)},
          {"provenance",
           {{"host", host},
            {"started_at", started_at},
            {"finished_at", finished_at},
            {"wall_time_s", r.wall_time_s},
            {"engine", engine_json()}}},
          {"snapshot", dump_json(r.final_state, r.shear_effects, r.final_settings)}};
}

Json batch_failure_json(const BatchJob& job, const std::exception& e, bool retryable) {
  return {{"job_id", job.job_id}, {"attempt", job.attempt}, {"error", error_json(e)}, {"retryable", retryable}};
}

Json batch_results_json(std::int64_t export_id, Json results, Json failures) {
  return {{"format", "dilatancy-results"},
          {"version", 1},
          {"export_id", export_id},
          {"results", std::move(results)},
          {"failures", std::move(failures)}};
}

}  // namespace dilatancy::json
