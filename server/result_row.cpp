#include "result_row.hpp"

#include <cmath>
#include <optional>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "object_reader.hpp"

namespace dilatancy::service {

using Json = nlohmann::json;

namespace {

// A provenance time: finite and >= 0.
double provenance_number(const json::ObjectReader& p, const char* key) {
  const double v = p.number(key);
  if (!std::isfinite(v) || v < 0) throw InvalidParameter(p.field(key), "must be a finite number >= 0");
  return v;
}

// A provenance string: required, any length up to 1000 (an empty build type is a build's own).
std::string provenance_text(const json::ObjectReader& p, const char* key) {
  const auto v = p.optional_text(key);
  if (!v) throw InvalidParameter(p.field(key), "is required: a string");
  if (v->size() > 1000) throw InvalidParameter(p.field(key), "must be a string of at most 1000 characters");
  return *v;
}

}  // namespace

// Read through the one strict reader (object_reader.hpp): the result's keys are those the engine
// writes (a key it does not is refused, naming it), the provenance's those a worker or an
// archive sends.
ResultRecord result_row_of(const Store::JobIdentity& job, const Json& result, const Json& prov,
                           const Json* snapshot, const std::string& worker_id, const std::string& at) {
  const json::ObjectReader r(result, at + "result", json::protocol_result_keys());
  ResultRecord row;
  row.pressure = job.pressure;
  row.gamma = job.gamma;
  row.mu = job.mu;
  row.seed = job.seed;
  // Every measured field of the table; an optional one absent (an older engine) is null.
  for (std::size_t i = 0; i < kResultFieldCount; ++i) {
    const ResultField& f = kResultFields[i];
    row.values[i] = r.nullable_number(f.name, f.required);
  }
  row.result_json = result.dump();
  if (snapshot && !snapshot->is_null()) {
    if (!snapshot->is_object()) throw InvalidParameter(at + "snapshot", "must be an object (dump_json) or null");
    row.snapshot_json = snapshot->dump();
  }
  const json::ObjectReader p(prov, at + "provenance",
                             {"host", "started_at", "finished_at", "wall_time_s", "cpu_time_s", "engine", "slurm_job"});
  const json::ObjectReader engine(p.object("engine"), p.field("engine"), {"version", "git_commit", "build_type"});
  row.engine_version = provenance_text(engine, "version");
  // The result is stored under the job's identity, which names the server's engine version.
  if (row.engine_version != build_info().version)
    throw ApiError(409, "the result comes from engine " + row.engine_version + ", the job is for engine " +
                            build_info().version, engine.field("version"));
  row.git_commit = provenance_text(engine, "git_commit");
  row.build_type = provenance_text(engine, "build_type");
  row.host = provenance_text(p, "host");
  row.started_at = provenance_number(p, "started_at");
  row.finished_at = provenance_number(p, "finished_at");
  row.wall_time_s = provenance_number(p, "wall_time_s");
  // The engine thread's CPU time; workers before issue 7 send none.
  if (p.nullable_number("cpu_time_s")) row.cpu_time_s = provenance_number(p, "cpu_time_s");
  if (const Json* v = p.find("slurm_job"); v && !v->is_null()) {
    bool ok = v->is_string() && !v->get<std::string>().empty() && v->get<std::string>().size() <= 100;
    if (ok)
      for (char c : v->get<std::string>()) ok = ok && ((c >= '0' && c <= '9') || c == '_');
    if (!ok) throw InvalidParameter(p.field("slurm_job"), "must be a Slurm job id (digits, '_'), got " + v->dump());
    row.slurm_job = v->get<std::string>();
  }
  row.worker_id = worker_id;
  return row;
}

}  // namespace dilatancy::service
