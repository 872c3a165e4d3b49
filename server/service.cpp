#include "service.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <limits>
#include <map>
#include <tuple>
#include <fstream>
#include <vector>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "launcher.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

namespace {

// Reads the fields of a worker's request strictly: each getter names the field it checks.
class Body {
 public:
  Body(const Json& j, std::initializer_list<const char*> known) : j_(j) {
    if (!j.is_object()) throw InvalidParameter("body", "must be a JSON object");
    for (const auto& item : j.items()) {
      bool ok = false;
      for (const char* k : known) ok = ok || item.key() == k;
      if (!ok) throw InvalidParameter(item.key(), "unknown key");
    }
  }
  std::string text(const char* key, std::size_t max = 200) const {
    if (!j_.contains(key) || !j_[key].is_string())
      throw InvalidParameter(key, "is required: a string of 1 to " + std::to_string(max) + " characters");
    std::string s = j_[key].get<std::string>();
    if (s.empty() || s.size() > max)
      throw InvalidParameter(key, "must be a string of 1 to " + std::to_string(max) + " characters");
    return s;
  }
  int attempt() const {
    if (!j_.contains("attempt") || !j_["attempt"].is_number_integer() || j_["attempt"].get<long long>() < 1 ||
        j_["attempt"].get<long long>() > 1000000)
      throw InvalidParameter("attempt", "is required: the integer attempt number given by the claim");
    return j_["attempt"].get<int>();
  }
  const Json& object(const char* key) const {
    if (!j_.contains(key) || !j_[key].is_object()) throw InvalidParameter(key, "is required: an object");
    return j_[key];
  }
  bool has(const char* key) const { return j_.contains(key); }
  const Json& raw() const { return j_; }

 private:
  const Json& j_;
};

[[noreturn]] void no_sweep(Id id, const char* field = "id") {
  throw ApiError(404, "no sweep " + std::to_string(id), field);
}

[[noreturn]] void no_job(Id id) { throw ApiError(404, "no job " + std::to_string(id), "id"); }

Hold hold_of(Id job, const Body& b) { return Hold{job, b.text("worker_id"), b.attempt()}; }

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

// Only these progress fields are kept, each checked: the row is rewritten at every beat.
Json progress_of(const Json& p) {
  Json out = Json::object();
  if (!p.is_object()) throw InvalidParameter("progress", "must be an object");
  for (const char* key : {"fraction", "cycle", "cycles_total", "phi"})
    if (p.contains(key) && !p[key].is_null()) {  // null: not known yet (φ before growth ends)
      if (!p[key].is_number() || !std::isfinite(p[key].get<double>()))
        throw InvalidParameter(std::string("progress.") + key, "must be a finite number");
      out[key] = p[key];
    }
  if (p.contains("phi_cycles") && !p["phi_cycles"].is_null()) {
    const Json& cycles = p["phi_cycles"];
    if (!cycles.is_array() || cycles.size() > 200000)
      throw InvalidParameter("progress.phi_cycles", "must be an array of at most 200000 numbers");
    for (const Json& v : cycles)
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw InvalidParameter("progress.phi_cycles", "must hold finite numbers only");
    out["phi_cycles"] = cycles;
  }
  if (p.contains("phase")) {
    if (!p["phase"].is_string() || p["phase"].get<std::string>().size() > 40)
      throw InvalidParameter("progress.phase", "must be a short string");
    out["phase"] = p["phase"];
  }
  return out;
}

std::string csv_number(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());
  return buf;
}

}  // namespace

Service::Service(Store& store, EventHub& events, ServiceConfig config)
    : store_(store), events_(events), config_(config) {}

Json Service::health() {
  return {{"ok", true},
          {"engine", json::engine_json()},
          {"workers",
           {{"local", config_.local_workers},
            {"active", store_.active_workers(now_seconds(), config_.lease_s)}}},
          {"lease_s", config_.lease_s},
          {"max_attempts", config_.max_attempts},
          {"max_jobs_per_sweep", kMaxJobsPerSweep}};
}

Json Service::presets() {
  Json list = Json::array();
  for (const Preset& p : dilatancy::presets())
    list.push_back({{"name", p.name}, {"description", p.description}, {"params", json::to_json(preset_params(p.name))}});
  return {{"presets", list}};
}

Json Service::submit_sweep(const Json& body) {
  const SweepSpec spec = parse_sweep(body);
  const SweepCreated c =
      store_.create_sweep(spec.name, spec.priority, body.dump(), spec.jobs, config_.max_attempts, now_seconds());
  publish_sweep(c.id);
  return {{"id", c.id}, {"jobs", c.jobs}, {"reused", c.reused}, {"url", "/api/sweeps/" + std::to_string(c.id)}};
}

Json Service::sweeps() {
  Json list = Json::array();
  const double now = now_seconds();
  for (Id id : store_.sweep_ids())
    if (auto s = store_.sweep(id, now, config_.lease_s)) list.push_back(std::move(*s));
  return {{"sweeps", list}};
}

Json Service::sweep(Id id) {
  auto s = store_.sweep(id, now_seconds(), config_.lease_s);
  if (!s) no_sweep(id);
  return *s;
}

Json Service::cancel_sweep(Id id) {
  if (!store_.sweep_exists(id)) no_sweep(id);
  const int n = store_.cancel_sweep(id, now_seconds());
  publish_sweep(id);
  return {{"cancelled", n}};
}

Json Service::retry_sweep(Id id) {
  if (!store_.sweep_exists(id)) no_sweep(id);
  const int n = store_.retry_sweep(id);
  if (n == 0) throw ApiError(409, "sweep " + std::to_string(id) + " has no failed jobs to retry");
  publish_sweep(id);
  return {{"requeued", n}};
}

Json Service::update_sweep(Id id, const Json& body) {
  if (!body.is_object()) throw InvalidParameter("body", "must be a JSON object");
  for (const auto& item : body.items())
    if (item.key() != "priority") throw InvalidParameter(item.key(), "unknown key; known: priority");
  if (!body.contains("priority")) throw InvalidParameter("priority", "is required");
  // Read as a double, as POST /api/sweeps does: 5.0 is 5, and 2^64 − 1 cannot wrap around.
  const Json& p = body["priority"];
  const double v = p.is_number() ? p.get<double>() : NAN;
  if (!(v == std::floor(v) && v >= -kMaxPriority && v <= kMaxPriority))
    throw InvalidParameter("priority", "must be an integer in [-" + std::to_string(kMaxPriority) + ", " +
                                           std::to_string(kMaxPriority) + "], got " + p.dump());
  if (!store_.set_priority(id, static_cast<int>(v))) no_sweep(id);
  publish_sweep(id);
  return sweep(id);
}

Json Service::sweep_jobs(Id id, const std::optional<std::string>& state, int limit, int offset) {
  if (!store_.sweep_exists(id)) no_sweep(id);
  return store_.sweep_jobs(id, state, limit, offset);
}

Json Service::job(Id id) {
  auto j = store_.job(id, true);
  if (!j) no_job(id);
  return *j;
}

Json Service::results(const ResultFilter& f, int limit, int offset) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  return store_.results(f, limit, offset);
}

std::string Service::results_csv(const ResultFilter& f) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  static const char* kColumns[] = {"job_id", "sweep_id", "pressure", "gamma", "mu", "seed", "delta_phi",
                                   "delta_phi_err", "phi0", "storage_modulus", "loss_modulus",
                                   "engine_version", "finished_at"};
  std::string out;
  for (const char* c : kColumns) out += std::string(out.empty() ? "" : ",") + c;
  out += "\n";
  store_.for_each_result(f, [&](const Json& row) {
    bool first = true;
    for (const char* c : kColumns) {
      if (!first) out += ",";
      first = false;
      const Json& v = row[c];
      out += v.is_string() ? v.get<std::string>() : csv_number(v);  // versions carry no commas
    }
    out += "\n";
  });
  return out;
}

Json Service::aggregate_results(const ResultFilter& f) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  // Values equal to 9 significant digits are one group: a log range computed by two sweeps
  // may differ in the last bits.
  const auto key_of = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.8e", v);
    return std::strtod(buf, nullptr);
  };
  struct Group {
    double pressure = 0, mu = 0, gamma = 0;
    std::vector<double> delta_phi, delta_phi_err, phi0, storage, loss;
  };
  std::map<std::tuple<double, double, double>, Group> groups;
  store_.for_each_result(f, [&](const Json& row) {
    const double p = row["pressure"].get<double>(), mu = row["mu"].get<double>(), g = row["gamma"].get<double>();
    // The group shows the first row's values (its key is rounded).
    Group& grp = groups.try_emplace({key_of(p), key_of(mu), key_of(g)}, Group{p, mu, g, {}, {}, {}, {}, {}})
                     .first->second;
    const auto add = [&](std::vector<double>& to, const char* key) {
      if (row[key].is_number()) to.push_back(row[key].get<double>());
    };
    add(grp.delta_phi, "delta_phi");
    add(grp.delta_phi_err, "delta_phi_err");
    add(grp.phi0, "phi0");
    add(grp.storage, "storage_modulus");
    add(grp.loss, "loss_modulus");
  });
  const auto mean = [](const std::vector<double>& v) {
    if (v.empty()) return Json(nullptr);
    double s = 0;
    for (double x : v) s += x;
    return Json(s / static_cast<double>(v.size()));
  };
  Json out = Json::array();
  for (const auto& [key, g] : groups) {
    const std::size_t n = g.delta_phi.size();
    Json sem = nullptr;
    if (n > 1) {
      const double m = mean(g.delta_phi).get<double>();
      double ss = 0;
      for (double x : g.delta_phi) ss += (x - m) * (x - m);
      sem = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
    }
    out.push_back({{"pressure", g.pressure},
                   {"mu", g.mu},
                   {"gamma", g.gamma},
                   {"n", n},
                   {"delta_phi", mean(g.delta_phi)},
                   {"delta_phi_err", n > 1 ? sem : mean(g.delta_phi_err)},
                   {"delta_phi_sem", sem},
                   {"phi0", mean(g.phi0)},
                   {"storage_modulus", mean(g.storage)},
                   {"loss_modulus", mean(g.loss)}});
  }
  return {{"groups", out}, {"total", out.size()}};
}

std::string Service::snapshot(Id job) {
  if (!store_.job_exists(job)) no_job(job);
  auto s = store_.snapshot(job);
  if (!s) throw ApiError(404, "job " + std::to_string(job) + " has no snapshot (not done, or computed before snapshots were kept)", "id");
  return *s;
}

std::optional<Json> Service::claim(const Json& body) {
  const Body b(body, {"worker_id", "host", "engine_version", "remaining_s", "slurm_job"});
  ClaimRequest q;
  q.worker_id = b.text("worker_id");
  q.host = b.text("host", 255);
  const std::string version = b.text("engine_version", 100);
  if (version != build_info().version)
    throw ApiError(409, "worker engine version " + version + " differs from the server's " +
                            build_info().version + "; job identities carry the version",
                   "engine_version");
  if (b.has("slurm_job")) {
    const std::string job = b.text("slurm_job", 100);
    for (char c : job)
      if (!((c >= '0' && c <= '9') || c == '_'))
        throw InvalidParameter("slurm_job", "must be a Slurm job id (digits, '_' for an array task), got \"" + job + "\"");
    q.slurm_job = job;
  }
  if (b.has("remaining_s")) {
    const Json& r = body["remaining_s"];
    if (!r.is_number() || !std::isfinite(r.get<double>()) || r.get<double>() < 0 || r.get<double>() > 1e9)
      throw InvalidParameter("remaining_s", "must be a number of seconds in [0, 1e9], got " + r.dump());
    // Only jobs that fit, with room for a slower node; nothing at all when too little is left.
    const double fits = (r.get<double>() - kPilotMarginS) / kPilotSafetyFactor;
    if (fits <= 0) return std::nullopt;
    q.max_estimated_s = fits;
  }
  auto c = store_.claim(q, config_.lease_s, now_seconds());
  if (!c) return std::nullopt;
  publish_changes(c->job_id, c->sweep_id);
  return Json{{"job", {{"id", c->job_id}, {"attempt", c->attempt}, {"params", Json::parse(c->params_json)}}},
              {"lease_s", config_.lease_s},
              {"heartbeat_s", config_.lease_s / 3}};
}

Json Service::heartbeat(Id job, const Json& body) {
  const Body b(body, {"worker_id", "attempt", "progress"});
  const Hold h = hold_of(job, b);
  const Json progress = b.has("progress") ? progress_of(b.raw()["progress"]) : Json::object();
  Id sweep_id = 0;
  const HoldState s = store_.heartbeat(h, progress.dump(), config_.lease_s, now_seconds(), &sweep_id);
  if (s == HoldState::current) {
    publish_changes(job, sweep_id);
    return {{"continue", true}};
  }
  if (!store_.job_exists(job)) no_job(job);
  return {{"continue", false}, {"reason", s == HoldState::cancelled ? "cancelled" : "lease lost"}};
}

namespace {

// A result as the store keeps it, from a worker's report or an imported file; `at` prefixes
// the fields named in errors ("" for a worker, "results[3]." for an import).
ResultRow result_row_of(const Store::JobIdentity& job, const Json& result, const Json& prov,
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
  ResultRow row;
  row.pressure = job.pressure;
  row.gamma = job.gamma;
  row.mu = job.mu;
  row.seed = job.seed;
  wrap([&] {
    row.delta_phi = result_number(result, "delta_phi");
    row.delta_phi_err = result_number(result, "delta_phi_err");
    row.phi0 = result_number(result, "phi0");
    row.storage_modulus = result_number(result, "storage_modulus");
    row.loss_modulus = result_number(result, "loss_modulus");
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
    return 0;
  });
  row.worker_id = worker_id;
  return row;
}

}  // namespace

Json Service::report_result(Id job, const Json& body) {
  const Body b(body, {"worker_id", "attempt", "result", "provenance", "snapshot"});
  const Hold h = hold_of(job, b);
  const Json& result = b.object("result");
  const Json& prov = b.object("provenance");
  auto j = store_.job_identity(job);
  if (!j) no_job(job);
  const ResultRow row = result_row_of(*j, result, prov, b.has("snapshot") ? &body["snapshot"] : nullptr,
                                      h.worker_id, "");
  bool duplicate = false, found = false;
  const auto changed = store_.store_result(job, row, now_seconds(), &duplicate, &found);
  for (const JobChange& c : changed) publish_changes(c.job_id, c.sweep_id);
  return {{"stored", true}, {"duplicate", duplicate}};
}

Json Service::report_failure(Id job, const Json& body) {
  const Body b(body, {"worker_id", "attempt", "error", "retryable"});
  const Hold h = hold_of(job, b);
  const Json& error = b.object("error");
  if (!b.has("retryable") || !body["retryable"].is_boolean())
    throw InvalidParameter("retryable", "is required: true or false");
  std::string message = error.contains("error") && error["error"].is_string() ? error["error"].get<std::string>()
                                                                              : error.dump();
  if (message.size() > 2000) message.resize(2000);
  auto c = store_.fail(h, message, body["retryable"].get<bool>(), now_seconds());
  if (!c) {
    if (!store_.job_exists(job)) no_job(job);
    return {{"ignored", true}};
  }
  publish_changes(c->job_id, c->sweep_id);
  return {{"ignored", false}};
}

Json Service::release(Id job, const Json& body) {
  const Body b(body, {"worker_id", "attempt"});
  auto c = store_.release(hold_of(job, b));
  if (!c) {
    if (!store_.job_exists(job)) no_job(job);
    return {{"released", false}};
  }
  publish_changes(c->job_id, c->sweep_id);
  return {{"released", true}};
}

void Service::expire_leases() {
  for (const JobChange& c : store_.expire_leases(now_seconds())) publish_changes(c.job_id, c.sweep_id);
}

void Service::publish_changes(Id job_id, Id sweep_id) {
  if (auto e = store_.job_event(job_id)) events_.publish("job", *e);
  publish_sweep(sweep_id);
}

void Service::publish_sweep(Id sweep_id) {
  auto s = store_.sweep(sweep_id, now_seconds(), config_.lease_s);
  if (!s) return;
  events_.publish("sweep", {{"id", sweep_id},
                            {"state", (*s)["state"]},
                            {"counts", (*s)["counts"]},
                            {"progress", (*s)["progress"]},
                            {"eta_s", (*s)["eta_s"]}});
}

namespace {

// An integer body field in [lo, hi] (5.0 is 5); `fallback` when absent.
long long integer_field(const Json& body, const char* key, long long lo, long long hi,
                        std::optional<long long> fallback) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!body.contains(key)) {
    if (fallback) return *fallback;
    throw InvalidParameter(key, "is required: " + range);
  }
  const Json& v = body[key];
  const double d = v.is_number() ? v.get<double>() : NAN;
  if (!(d == std::floor(d) && d >= static_cast<double>(lo) && d <= static_cast<double>(hi)))
    throw InvalidParameter(key, "must be " + range + ", got " + v.dump());
  return static_cast<long long>(d);
}

std::optional<std::string> text_field(const Json& body, const char* key) {
  if (!body.contains(key)) return std::nullopt;
  if (!body[key].is_string()) throw InvalidParameter(key, "must be a string, got " + body[key].dump());
  return body[key].get<std::string>();
}

void check_keys(const Json& body, std::initializer_list<const char*> known) {
  if (!body.is_object()) throw InvalidParameter("body", "must be a JSON object");
  std::string list;
  for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  for (const auto& item : body.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || item.key() == k;
    if (!ok) throw InvalidParameter(item.key(), "unknown key; known: " + list);
  }
}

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
        throw InvalidParameter(at + item.key(), "unknown key; known: job_id, attempt, result, provenance, snapshot");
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
    if (!f.is_object() || !f.contains("job_id") || !f["job_id"].is_number_integer())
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

  int stored = 0, duplicates = 0, failed = 0, ignored = 0;
  const double now = now_seconds();
  for (const Checked& c : rows) {
    bool duplicate = false, found = false;
    const auto changed = store_.store_result(c.job, c.row, now, &duplicate, &found);
    (duplicate ? duplicates : stored) += 1;
    for (const JobChange& ch : changed) publish_changes(ch.job_id, ch.sweep_id);
  }
  for (const Failure& f : fails) {
    auto c = store_.fail(f.hold, f.error, f.retryable, now);
    if (!c) {
      ++ignored;  // no longer the export's attempt (its lease ran out, another worker took it)
      continue;
    }
    ++failed;
    publish_changes(c->job_id, c->sweep_id);
  }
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

namespace {

[[noreturn]] void slurm_failed(const slurm::SlurmError& e, const std::string& id) {
  if (e.unknown_job()) throw ApiError(404, "Slurm knows no job " + id + " (finished pilots are forgotten after slurmctld's MinJobAge)", "id");
  throw ApiError(502, e.what());
}

}  // namespace

Json Service::submit_pilots(const Json& body) {
  check_keys(body, {"pilots", "concurrent", "time_limit", "partition", "account", "cpus_per_task", "server"});
  slurm::PilotSpec spec;
  spec.pilots = static_cast<int>(integer_field(body, "pilots", 1, slurm::kMaxPilots, std::nullopt));
  if (body.contains("concurrent"))
    spec.concurrent = static_cast<int>(integer_field(body, "concurrent", 1, spec.pilots, std::nullopt));
  const auto limit = text_field(body, "time_limit");
  if (!limit) throw InvalidParameter("time_limit", "is required: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S");
  spec.time_limit = *limit;
  spec.cpus_per_task = static_cast<int>(integer_field(body, "cpus_per_task", 1, slurm::kMaxCpusPerTask, 1));
  spec.partition = text_field(body, "partition");
  spec.account = text_field(body, "account");
  spec.server = text_field(body, "server").value_or(pilots_.public_url);
  spec.worker_bin = pilots_.worker_bin;
  spec.dir = pilots_.dir;
  slurm::validate(spec);  // before the token file is written
  if (!pilots_.token.empty()) {
    ::mkdir(spec.dir.c_str(), 0700);
    const std::string path = spec.dir + "/token";
    const std::string tmp = path + ".tmp";
    const mode_t old = ::umask(077);
    {
      std::ofstream f(tmp, std::ios::trunc);
      f << pilots_.token << "\n";
      f.flush();
    }
    ::umask(old);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw ApiError(500, "cannot write the pilots' token file " + path);
    spec.token_file = path;
  }
  slurm::Submitted out;
  try {
    out = slurm::submit(spec);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, "");
  }
  return {{"array_job_id", out.array_job_id},
          {"pilots", spec.pilots},
          {"concurrent", spec.concurrent.value_or(spec.pilots)},
          {"time_limit_s", slurm::parse_time_limit(spec.time_limit)},
          {"server", spec.server},
          {"script", out.script_path},
          {"url", "/api/slurm/pilots/" + out.array_job_id}};
}

Json Service::pilots(const std::string& id) {
  std::vector<slurm::PilotState> tasks;
  try {
    tasks = slurm::status(id);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, id);
  }
  Json list = Json::array();
  Json counts = Json::object();
  for (const slurm::PilotState& p : tasks) {
    list.push_back({{"job_id", p.job_id}, {"state", p.state}, {"node", p.node}, {"run_time", p.run_time},
                    {"reason", p.reason}});
    counts[p.state] = counts.value(p.state, 0) + 1;
  }
  return {{"array_job_id", id}, {"tasks", list}, {"counts", counts}};
}

Json Service::cancel_pilots(const std::string& id) {
  try {
    slurm::cancel(id);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, id);
  }
  return {{"array_job_id", id}, {"cancelled", true}};
}

}  // namespace dilatancy::service
