#include "result_row.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"

namespace dilatancy::service {

using Json = nlohmann::json;

namespace {

// A number of the engine's result: null stays null (the engine writes non-finite values so).
std::optional<double> result_number(const Json& result, const char* key) {
  const std::string field = std::string("result.") + key;
  if (!result.contains(key)) throw InvalidParameter(field, "is required: a number or null");
  const Json& v = result[key];
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) throw InvalidParameter(field, "must be a number or null");
  return v.get<double>();
}

double provenance_number(const Json& p, const char* key) {
  const std::string field = std::string("provenance.") + key;
  if (!p.contains(key) || !p[key].is_number()) throw InvalidParameter(field, "is required: a number");
  const double v = p[key].get<double>();
  if (!std::isfinite(v) || v < 0) throw InvalidParameter(field, "must be a finite number >= 0");
  return v;
}

std::string provenance_text(const Json& p, const char* key, const std::string& prefix) {
  const std::string field = prefix + key;
  if (!p.contains(key) || !p[key].is_string()) throw InvalidParameter(field, "is required: a string");
  return p[key].get<std::string>();
}

}  // namespace

ResultRecord result_row_of(const Store::JobIdentity& job, const Json& result, const Json& prov,
                        const Json* snapshot, const std::string& worker_id, const std::string& at) {
  const auto field = [&](const std::string& f) { return at + f; };
  const auto wrap = [&](auto&& read) {
    try {
      return read();
    } catch (const InvalidParameter& e) {
      if (at.empty()) throw;
      const std::string what = e.what();
      throw InvalidParameter(field(e.field()), what.substr(std::min(what.size(), e.field().size() + 2)));
    }
  };
  ResultRecord row;
  row.pressure = job.pressure;
  row.gamma = job.gamma;
  row.mu = job.mu;
  row.seed = job.seed;
  wrap([&] {
    // Every measured field of the table; an optional one absent (an older engine) is null.
    for (std::size_t i = 0; i < kResultFieldCount; ++i) {
      const ResultField& f = kResultFields[i];
      if (f.required || result.contains(f.name)) row.values[i] = result_number(result, f.name);
    }
    return 0;
  });
  row.result_json = result.dump();
  if (snapshot && !snapshot->is_null()) {
    if (!snapshot->is_object()) throw InvalidParameter(field("snapshot"), "must be an object (dump_json) or null");
    row.snapshot_json = snapshot->dump();
  }
  if (!prov.contains("engine") || !prov["engine"].is_object())
    throw InvalidParameter(field("provenance.engine"), "is required: {\"version\", \"git_commit\", \"build_type\"}");
  const Json& engine = prov["engine"];
  wrap([&] {
    row.engine_version = provenance_text(engine, "version", "provenance.engine.");
    return 0;
  });
  // The result is stored under the job's identity, which names the server's engine version.
  if (row.engine_version != build_info().version)
    throw ApiError(409, "the result comes from engine " + row.engine_version + ", the job is for engine " +
                            build_info().version, field("provenance.engine.version"));
  wrap([&] {
    row.git_commit = provenance_text(engine, "git_commit", "provenance.engine.");
    row.build_type = provenance_text(engine, "build_type", "provenance.engine.");
    row.host = provenance_text(prov, "host", "provenance.");
    row.started_at = provenance_number(prov, "started_at");
    row.finished_at = provenance_number(prov, "finished_at");
    row.wall_time_s = provenance_number(prov, "wall_time_s");
    // The engine thread's CPU time; workers before issue 7 send none.
    if (prov.contains("cpu_time_s") && !prov["cpu_time_s"].is_null())
      row.cpu_time_s = provenance_number(prov, "cpu_time_s");
    return 0;
  });
  if (prov.contains("slurm_job") && !prov["slurm_job"].is_null()) {
    const Json& v = prov["slurm_job"];
    bool ok = v.is_string() && !v.get<std::string>().empty() && v.get<std::string>().size() <= 100;
    if (ok)
      for (char c : v.get<std::string>()) ok = ok && ((c >= '0' && c <= '9') || c == '_');
    if (!ok) throw InvalidParameter(field("provenance.slurm_job"), "must be a Slurm job id (digits, '_'), got " + v.dump());
    row.slurm_job = v.get<std::string>();
  }
  row.worker_id = worker_id;
  return row;
}

}  // namespace dilatancy::service
