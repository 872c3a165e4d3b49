#include "batch_json.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "object_reader.hpp"

namespace dilatancy::json {

namespace {

using Json = nlohmann::json;

std::string message_of(const InvalidParameter& e) {
  const std::string what = e.what();
  return what.substr(std::min(what.size(), e.field().size() + 2));
}

}  // namespace

// Read through the one strict reader (object_reader.hpp): a key the export does not write is
// refused, naming it; ids and attempts come back as the server handed them out.
Batch batch_from_json(const Json& j) {
  if (!j.is_object()) throw InvalidParameter("batch", "must be a JSON object (POST /api/offline/export writes one)");
  const ObjectReader b(j, "", {"format", "version", "export_id", "created_at", "lease_expires", "engine_version", "jobs"},
                       "batch");
  const Json* format = b.find("format");
  if (!format || *format != "dilatancy-batch") throw InvalidParameter("format", "must be \"dilatancy-batch\"");
  b.exact_integer("version", 1, 1);  // the one format so far
  Batch out;
  out.export_id = b.exact_integer("export_id", 1, std::numeric_limits<std::int64_t>::max());
  b.optional_number("created_at");
  b.optional_number("lease_expires");
  out.engine_version = b.text("engine_version", 200);
  if (out.engine_version != build_info().version)
    throw InvalidParameter("engine_version", "the batch is for engine " + out.engine_version + ", this is engine " +
                                                 build_info().version + "; the results would answer other jobs");
  const Json& jobs = b.required("jobs", "is required: an array");
  if (!jobs.is_array()) throw InvalidParameter("jobs", "must be an array");
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string at = "jobs[" + std::to_string(i) + "]";
    const ObjectReader job(jobs[i], at, {"job_id", "attempt", "identity", "params"}, "batch");
    BatchJob bj;
    bj.job_id = job.exact_integer("job_id", 1, std::numeric_limits<std::int64_t>::max());
    bj.attempt = job.exact_integer("attempt", 1, 1000000);
    job.optional_text("identity");
    const Json& params = job.required("params", "is required: an object of parameters");
    try {
      bj.params = protocol_params_from_json(params);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(e.field() == "protocol" ? at + ".params" : at + ".params." + e.field(), message_of(e));
    }
    out.jobs.push_back(std::move(bj));
  }
  return out;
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
