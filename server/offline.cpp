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
#include "object_reader.hpp"
#include "records_json.hpp"
#include "result_row.hpp"
#include "service.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

namespace {

constexpr double kMinExportLeaseS = 60;
constexpr double kMaxExportLeaseS = 30 * 86400.0;
constexpr long long kMaxExportJobs = 100000;
constexpr Id kMaxId = std::numeric_limits<Id>::max() / 2;

using json::ObjectReader;

}  // namespace

Json Service::export_jobs(const Json& body) {
  const ObjectReader b(body, "", {"limit", "lease_s", "sweep"});
  const int limit = static_cast<int>(b.integer("limit", 1, kMaxExportJobs));
  const Json* lease = b.find("lease_s");
  if (!lease || !lease->is_number() ||
      !(lease->get<double>() >= kMinExportLeaseS && lease->get<double>() <= kMaxExportLeaseS))
    throw InvalidParameter("lease_s", "is required: seconds in [60, 2592000] (30 days) the file has to bring its results back, got " +
                                          (lease ? lease->dump() : std::string("nothing")));
  const std::optional<Id> sweep = b.optional_integer("sweep", 1, kMaxId);
  if (sweep && !store_.sweep_exists(*sweep)) no_sweep(*sweep, "sweep");
  const double now = now_seconds();
  const ExportCreated e = store_.export_jobs(limit, sweep, lease->get<double>(), now);
  Json jobs = Json::array();
  std::vector<Id> sweeps;
  for (const Claim& c : e.jobs) {
    jobs.push_back({{"job_id", c.job_id}, {"attempt", c.attempt}, {"identity", c.identity},
                    {"params", Json::parse(c.params_json)}});
    if (std::find(sweeps.begin(), sweeps.end(), c.sweep_id) == sweeps.end()) sweeps.push_back(c.sweep_id);
  }
  for (const Claim& c : e.jobs)
    if (auto ev = store_.job_event(c.job_id)) events_.publish("job", to_json(*ev));
  for (Id sw : sweeps) publish_sweep(sw);
  return {{"format", "dilatancy-batch"}, {"version", 1}, {"export_id", e.id}, {"created_at", now},
          {"lease_expires", e.lease_expires}, {"engine_version", build_info().version}, {"jobs", jobs}};
}

Json Service::import_results(const Json& body) {
  const ObjectReader b(body, "", {"format", "version", "export_id", "results", "failures"});
  const Json* format = b.find("format");
  if (!format || *format != "dilatancy-results")
    throw InvalidParameter("format", "must be \"dilatancy-results\" (what dilatancy-run --batch writes)");
  b.integer("version", 1, 1);
  const Id export_id = b.integer("export_id", 1, kMaxId);
  const std::string worker = export_worker_id(export_id);
  const auto list = [&](const char* key) -> const Json& {
    static const Json empty = Json::array();
    const Json* v = b.find(key);
    if (!v) return empty;
    if (!v->is_array()) throw InvalidParameter(key, "must be an array, got " + json::describe_value(*v));
    return *v;
  };
  const Json& results = list("results");
  const Json& failures = list("failures");

  // Everything is checked before anything is stored: a bad entry changes nothing.
  struct Checked {
    Id job;
    ResultRecord row;
  };
  std::vector<Checked> rows;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const std::string at = "results[" + std::to_string(i) + "].";
    const ObjectReader r(results[i], "results[" + std::to_string(i) + "]",
                         {"job_id", "attempt", "result", "provenance", "snapshot"});
    const Id job = r.exact_integer("job_id", 1, kMaxId);
    const auto identity = store_.job_identity(job);
    if (!identity) throw InvalidParameter(at + "job_id", "no job " + std::to_string(job) + " on this server");
    const Json& result = r.object("result");
    const Json& provenance = r.object("provenance");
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
    rows.push_back({job, result_row_of(*identity, result, provenance, r.find("snapshot"), worker, at)});
  }
  struct Failure {
    Hold hold;
    std::string error;
    bool retryable;
  };
  std::vector<Failure> fails;
  for (std::size_t i = 0; i < failures.size(); ++i) {
    const ObjectReader f(failures[i], "failures[" + std::to_string(i) + "]",
                         {"job_id", "attempt", "error", "retryable"});
    const Id job = f.exact_integer("job_id", 1, kMaxId);
    const int attempt = static_cast<int>(f.exact_integer("attempt", 1, 1000000));
    const Json& e = f.object("error");
    const bool retryable = f.boolean("retryable");
    std::string message = e.contains("error") && e["error"].is_string() ? e["error"].get<std::string>() : e.dump();
    if (message.size() > 2000) message.resize(2000);
    fails.push_back({Hold{job, worker, attempt}, message, retryable});
  }

  // One transaction: a batch that cannot be stored whole (a full disk: 503) stores nothing.
  std::vector<Store::ImportedResult> imported;
  imported.reserve(rows.size());
  for (Checked& c : rows) imported.push_back({c.job, std::move(c.row)});
  std::vector<Store::ImportedFailure> imported_failures;
  imported_failures.reserve(fails.size());
  for (Failure& f : fails) imported_failures.push_back({f.hold, std::move(f.error), f.retryable});
  const Store::ImportOutcome o = store_.import_batch(imported, imported_failures, now_seconds());
  std::vector<Id> sweeps;
  for (const JobChange& ch : o.changed) {
    publish_changes(ch.job_id, ch.sweep_id);
    sweeps.push_back(ch.sweep_id);
  }
  refine_after(sweeps);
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
