// The service's offline batches (API.md, "Offline batches"): queued jobs leased to a file,
// and the results file imported, checked whole before anything is stored.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "request_fields.hpp"
#include "result_row.hpp"
#include "service.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

namespace {

constexpr double kMinExportLeaseS = 60;
constexpr double kMaxExportLeaseS = 30 * 86400.0;
constexpr long long kMaxExportJobs = 100000;


}  // namespace

Json Service::export_jobs(const Json& body) {
  check_keys(body, {"limit", "lease_s", "sweep"});
  const int limit = static_cast<int>(integer_field(body, "limit", 1, kMaxExportJobs, std::nullopt));
  if (!body.contains("lease_s") || !body["lease_s"].is_number() ||
      !(body["lease_s"].get<double>() >= kMinExportLeaseS && body["lease_s"].get<double>() <= kMaxExportLeaseS))
    throw InvalidParameter("lease_s", "is required: seconds in [60, 2592000] (30 days) the file has to bring its results back, got " +
                                          (body.contains("lease_s") ? body["lease_s"].dump() : std::string("nothing")));
  std::optional<Id> sweep;
  if (body.contains("sweep")) {
    sweep = integer_field(body, "sweep", 1, std::numeric_limits<Id>::max() / 2, std::nullopt);
    if (!store_.sweep_exists(*sweep)) no_sweep(*sweep, "sweep");
  }
  const double now = now_seconds();
  const ExportCreated e = store_.export_jobs(limit, sweep, body["lease_s"].get<double>(), now);
  Json jobs = Json::array();
  std::vector<Id> sweeps;
  for (const Claim& c : e.jobs) {
    jobs.push_back({{"job_id", c.job_id}, {"attempt", c.attempt}, {"identity", c.identity},
                    {"params", Json::parse(c.params_json)}});
    if (std::find(sweeps.begin(), sweeps.end(), c.sweep_id) == sweeps.end()) sweeps.push_back(c.sweep_id);
  }
  for (const Claim& c : e.jobs)
    if (auto ev = store_.job_event(c.job_id)) events_.publish("job", *ev);
  for (Id sw : sweeps) publish_sweep(sw);
  return {{"format", "dilatancy-batch"}, {"version", 1}, {"export_id", e.id}, {"created_at", now},
          {"lease_expires", e.lease_expires}, {"engine_version", build_info().version}, {"jobs", jobs}};
}

Json Service::import_results(const Json& body) {
  check_keys(body, {"format", "version", "export_id", "results", "failures"});
  if (!body.contains("format") || body["format"] != "dilatancy-results")
    throw InvalidParameter("format", "must be \"dilatancy-results\" (what dilatancy-run --batch writes)");
  if (integer_field(body, "version", 1, 1, std::nullopt) != 1) throw InvalidParameter("version", "must be 1");
  const Id export_id = integer_field(body, "export_id", 1, std::numeric_limits<Id>::max() / 2, std::nullopt);
  const std::string worker = export_worker_id(export_id);
  const auto list = [&](const char* key) -> const Json& {
    static const Json empty = Json::array();
    if (!body.contains(key)) return empty;
    if (!body[key].is_array()) throw InvalidParameter(key, "must be an array");
    return body[key];
  };
  const Json& results = list("results");
  const Json& failures = list("failures");

  // Everything is checked before anything is stored: a bad entry changes nothing.
  struct Checked {
    Id job;
    ResultRow row;
  };
  std::vector<Checked> rows;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const std::string at = "results[" + std::to_string(i) + "].";
    const Json& r = results[i];
    if (!r.is_object()) throw InvalidParameter("results[" + std::to_string(i) + "]", "must be an object");
    for (const auto& item : r.items())
      if (item.key() != "job_id" && item.key() != "attempt" && item.key() != "result" &&
          item.key() != "provenance" && item.key() != "snapshot")
        throw unknown_key("results[" + std::to_string(i) + "]", item.key(), "job_id, attempt, result, provenance, snapshot");
    if (!r.contains("job_id") || !r["job_id"].is_number_integer())
      throw InvalidParameter(at + "job_id", "is required: the job's id");
    const Id job = r["job_id"].get<Id>();
    const auto identity = store_.job_identity(job);
    if (!identity) throw InvalidParameter(at + "job_id", "no job " + std::to_string(job) + " on this server");
    if (!r.contains("result") || !r["result"].is_object()) throw InvalidParameter(at + "result", "is required: an object");
    if (!r.contains("provenance") || !r["provenance"].is_object())
      throw InvalidParameter(at + "provenance", "is required: an object");
    const Json& result = r["result"];
    // The result must answer its job: the parameters it ran, made canonical, are the job's.
    if (!result.contains("params")) throw InvalidParameter(at + "result.params", "is required: the parameters that ran");
    ProtocolParams ran;
    try {
      ran = json::protocol_params_from_json(result["params"]);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(at + "result.params", e.what());
    }
    if (job_identity(ran) != identity->identity)
      throw InvalidParameter(at + "result.params", "answers other parameters than job " + std::to_string(job) +
                                                       " (its identity is " + identity->identity + ")");
    rows.push_back({job, result_row_of(*identity, result, r["provenance"],
                                       r.contains("snapshot") ? &r["snapshot"] : nullptr, worker, at)});
  }
  struct Failure {
    Hold hold;
    std::string error;
    bool retryable;
  };
  std::vector<Failure> fails;
  for (std::size_t i = 0; i < failures.size(); ++i) {
    const std::string at = "failures[" + std::to_string(i) + "].";
    const Json& f = failures[i];
    if (!f.is_object()) throw InvalidParameter("failures[" + std::to_string(i) + "]", "must be an object");
    for (const auto& item : f.items())
      if (item.key() != "job_id" && item.key() != "attempt" && item.key() != "error" && item.key() != "retryable")
        throw unknown_key("failures[" + std::to_string(i) + "]", item.key(), "job_id, attempt, error, retryable");
    if (!f.contains("job_id") || !f["job_id"].is_number_integer())
      throw InvalidParameter(at + "job_id", "is required: the job's id");
    if (!f.contains("attempt") || !f["attempt"].is_number_integer())
      throw InvalidParameter(at + "attempt", "is required: the attempt from the batch file");
    if (!f.contains("error") || !f["error"].is_object()) throw InvalidParameter(at + "error", "is required: an object");
    if (!f.contains("retryable") || !f["retryable"].is_boolean())
      throw InvalidParameter(at + "retryable", "is required: true or false");
    const Json& e = f["error"];
    std::string message = e.contains("error") && e["error"].is_string() ? e["error"].get<std::string>() : e.dump();
    if (message.size() > 2000) message.resize(2000);
    fails.push_back({Hold{f["job_id"].get<Id>(), worker, f["attempt"].get<int>()}, message, f["retryable"].get<bool>()});
  }

  // One transaction: a batch that cannot be stored whole (a full disk: 503) stores nothing.
  std::vector<Store::ImportedResult> imported;
  imported.reserve(rows.size());
  for (Checked& c : rows) imported.push_back({c.job, std::move(c.row)});
  std::vector<Store::ImportedFailure> imported_failures;
  imported_failures.reserve(fails.size());
  for (Failure& f : fails) imported_failures.push_back({f.hold, std::move(f.error), f.retryable});
  const Store::ImportOutcome o = store_.import_batch(imported, imported_failures, now_seconds());
  for (const JobChange& ch : o.changed) publish_changes(ch.job_id, ch.sweep_id);
  const int stored = o.stored, duplicates = o.duplicates, failed = o.failed, ignored = o.ignored;
  return {{"stored", stored}, {"duplicates", duplicates}, {"failed", failed}, {"ignored", ignored}};
}

int Service::fill_in_estimates() {
  int n = 0;
  for (const auto& [id, params] : store_.jobs_without_estimate()) {
    try {
      store_.set_estimate(id, estimated_seconds(json::protocol_params_from_json(Json::parse(params))));
      ++n;
    } catch (const std::exception&) {
      // Parameters this engine no longer reads: the job fails when a worker tries it.
    }
  }
  return n;
}

}  // namespace dilatancy::service
