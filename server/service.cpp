#include "service.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include "api_error.hpp"
#include "log_line.hpp"
#include "dilatancy/checkpoint.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "grid_axes.hpp"
#include "object_reader.hpp"
#include "records_json.hpp"
#include "result_row.hpp"
#include "study_analysis.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

namespace {

using json::ObjectReader;

// A worker's hold: the job in the path, the worker and attempt in the body.
Hold hold_of(Id job, const ObjectReader& b) {
  return Hold{job, b.text("worker_id", 200), static_cast<int>(b.exact_integer("attempt", 1, 1000000))};
}

// Only these progress fields are kept, each checked by the one strict reader: the row is
// rewritten at every beat, and a key the worker does not send is refused, naming it.
Json progress_of(const Json& p) {
  const ObjectReader r(p, "progress", {"fraction", "cycle", "cycles_total", "phi", "phi_cycles", "phase",
                                       "resumed_from", "resume_refused"});
  Json out = Json::object();
  for (const char* key : {"fraction", "cycle", "cycles_total", "phi"})
    if (const auto v = r.nullable_number(key)) {  // null: not known yet (φ before growth ends)
      if (!std::isfinite(*v)) throw InvalidParameter(r.field(key), "must be a finite number");
      out[key] = p[key];
    }
  if (const Json* cycles = r.find("phi_cycles"); cycles && !cycles->is_null()) {
    r.finite_numbers("phi_cycles", 200000);
    out["phi_cycles"] = *cycles;
  }
  if (const auto phase = r.optional_text("phase")) {
    if (phase->size() > 40) throw InvalidParameter(r.field("phase"), "must be a string of at most 40 characters");
    out["phase"] = *phase;
  }
  // Where a resumed attempt started (issue 16): {"step", "fraction", "position"} of the
  // checkpoint it went on from; or why the checkpoint it was handed was refused.
  if (const Json* from = r.find("resumed_from"); from && !from->is_null()) {
    const ObjectReader f(*from, r.field("resumed_from"), {"step", "fraction", "position"});
    f.exact_integer("step", 0, std::numeric_limits<long long>::max());
    if (const auto fraction = f.optional_number("fraction"); fraction && !std::isfinite(*fraction))
      throw InvalidParameter(f.field("fraction"), "must be a finite number");
    if (const auto position = f.optional_text("position"); position && position->size() > 200)
      throw InvalidParameter(f.field("position"), "must be a string of at most 200 characters");
    out["resumed_from"] = *from;
  }
  if (const Json* refused = r.find("resume_refused"); refused && !refused->is_null()) {
    const auto why = r.optional_text("resume_refused");
    if (why->size() > 1000) throw InvalidParameter(r.field("resume_refused"), "must be a string of at most 1000 characters");
    out["resume_refused"] = *why;
  }
  return out;
}

// A job's parameters as stored (an object text); an empty object for text that is none.
Json params_object(const std::string& text) {
  Json params = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  return params.is_object() ? params : Json::object();
}

// The same, with the parameters added since an older job was stored at the defaults it ran
// with: what it is compared and listed by (aggregate groups, CSV columns).
Json params_with_defaults(const std::string& text) {
  Json params = params_object(text);
  fill_later_params(params);
  return params;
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
    : store_(store), events_(events), config_(config), sweep_events_([this](Id id) { publish_sweep_now(id); }) {}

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
    list.push_back({{"name", p.name},
                    {"description", p.description},
                    {"params", json::to_json(preset_params(p.name))},
                    {"seconds_per_job", p.seconds_per_job > 0 ? Json(p.seconds_per_job) : Json(nullptr)},
                    {"measured_error", std::isfinite(p.measured_error) ? Json(p.measured_error) : Json(nullptr)},
                    {"error_basis", p.error_basis}});
  return {{"presets", list}};
}

Json Service::submit_sweep(const Json& body) {
  const SweepSpec spec = parse_sweep(body);
  check_goal_budget(spec);
  const double per_job = spec.jobs.empty() ? 0 : spec.estimated_seconds / static_cast<double>(spec.jobs.size());
  const double now = now_seconds();
  const RefinementRoundRecord first = initial_round(spec, now);
  const SweepCreated c = store_.create_sweep(spec.name, spec.priority, body.dump(), spec.jobs, config_.max_attempts,
                                             now, per_job, spec.estimate_measured, spec.study,
                                             spec.notes.description.value_or(""),
                                             Json(spec.notes.tags.value_or(std::vector<std::string>{})).dump(),
                                             spec.goal ? &first : nullptr);
  publish_sweep(c.id);
  if (spec.goal) refine_after({c.id});  // a grid of stored results only is refined at once
  return {{"id", c.id},
          {"jobs", c.jobs},
          {"reused", c.reused},
          {"url", "/api/sweeps/" + std::to_string(c.id)},
          {"estimated_cpu_s", spec.estimated_seconds},
          {"estimate_measured", spec.estimate_measured}};
}

std::optional<SweepSummary> Service::summary(Id id, double now) {
  auto s = store_.sweep(id, now);
  if (!s) return std::nullopt;
  std::optional<RefinementStatus> refinement = refinement_status(id, s->spec_json);
  SweepSummary out = summarise(std::move(*s), [&] { return store_.eta_facts(id, now, config_.lease_s); });
  apply_refinement(out, std::move(refinement));
  return out;
}

Json Service::study(Id id) {
  const auto s = summary(id, now_seconds());
  if (!s) no_sweep(id);
  const Json spec = Json::parse(s->sweep.spec_json);
  if (!spec.contains("study")) throw ApiError(404, "sweep " + std::to_string(id) + " is no study", "id");
  Json out = analyse_study(store_.study_rows(id), spec["study"]);
  out["sweep_id"] = id;
  out["name"] = s->sweep.name;
  out["state"] = std::string(to_string(s->state));
  return out;
}

std::string Service::study_csv(Id id) { return service::study_csv(study(id)); }

Json Service::sweeps(const std::optional<std::string>& tag) {
  Json list = Json::array();
  const double now = now_seconds();
  for (Id id : store_.sweep_ids(tag))
    if (const auto s = summary(id, now)) list.push_back(to_json(*s));
  return {{"sweeps", list}};
}

Json Service::sweep(Id id) {
  const auto s = summary(id, now_seconds());
  if (!s) no_sweep(id);
  return to_json(*s);
}

Json Service::cancel_sweep(Id id) {
  if (!store_.sweep_exists(id)) no_sweep(id);
  const int n = store_.cancel_sweep(id, now_seconds());
  store_.prune_checkpoints();
  publish_sweep(id);
  refine_after({id});  // a refining sweep stops, saying it was cancelled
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
  const ObjectReader b(body, "", {"priority", "description", "tags"});
  if (body.empty()) throw InvalidParameter("body", "names nothing to change: priority, description or tags");
  // Everything is checked before anything is written. The priority as POST /api/sweeps reads it.
  const std::optional<long long> priority = b.optional_integer("priority", -kMaxPriority, kMaxPriority);
  const SweepNotes notes = parse_notes(body);
  if (!store_.sweep_exists(id)) no_sweep(id);
  if (priority && !store_.set_priority(id, static_cast<int>(*priority))) no_sweep(id);
  if ((notes.description || notes.tags) &&
      !store_.set_notes(id, notes.description,
                        notes.tags ? std::optional<std::string>(Json(*notes.tags).dump()) : std::nullopt))
    no_sweep(id);
  publish_sweep(id);
  return sweep(id);
}

Json Service::sweep_jobs(Id id, const std::optional<JobState>& state, int limit, int offset) {
  if (!store_.sweep_exists(id)) no_sweep(id);
  return to_json(store_.sweep_jobs(id, state, limit, offset), limit, offset);
}

Json Service::job(Id id) {
  const auto j = store_.job(id);
  if (!j) no_job(id);
  return to_json(*j, store_.checkpoint(id, false));
}

Json Service::results(const ResultFilter& f, int limit, int offset) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  return to_json(store_.results(f, limit, offset), limit, offset);
}

std::string Service::results_csv(const ResultFilter& f) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  // The rows' columns first (as GET /api/results), then every other engine parameter, the
  // preset and the provenance (issue 16: every parameter a column, and where it came from).
  static const std::vector<std::string> kRow = [] {
    std::vector<std::string> k{"job_id", "sweep_id", "pressure", "gamma", "mu", "seed"};
    for (const ResultField& field : kResultFields) k.push_back(field.name);
    k.insert(k.end(), {"engine_version", "finished_at"});
    return k;
  }();
  static const std::vector<std::string> kParams = [] {
    std::vector<std::string> k;
    for (const ParamSpec& spec : protocol_param_specs())
      if (std::find(kRow.begin(), kRow.end(), spec.key) == kRow.end()) k.push_back(spec.key);
    return k;
  }();
  static const std::vector<std::string> kProvenance = {"preset",    "git_commit", "build_type", "host",
                                                       "worker_id", "started_at", "wall_time_s"};
  std::string out;
  for (const auto* cols : {&kRow, &kParams, &kProvenance})
    for (const auto& c : *cols) out += (out.empty() ? "" : ",") + c;
  out += "\n";
  // Texts here are versions, hashes, host and worker names and preset names: quoted when they
  // hold what CSV quotes.
  auto cell = [](const Json& v) -> std::string {
    if (v.is_null()) return "";
    if (!v.is_string()) return csv_number(v);
    const std::string t = v.get<std::string>();
    if (t.find_first_of(",\"\r\n") == std::string::npos) return t;
    std::string q = "\"";
    for (char c : t) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  store_.for_each_result_with_provenance(f, [&](const ResultRecord& result, const std::string& params_json,
                                                const ResultOrigin& origin) {
    const Json row = to_json(result), params = params_with_defaults(params_json), provenance = to_json(origin);
    // Appended piecewise: "," + cell(…) trips a false -Wrestrict in GCC 12.
    std::string line;
    for (const auto& c : kRow) {
      if (!line.empty()) line += ',';
      line += cell(row[c]);
    }
    for (const auto& c : kParams) {
      line += ',';
      line += cell(params.contains(c) ? params[c] : Json());
    }
    for (const auto& c : kProvenance) {
      line += ',';
      line += cell(provenance[c]);
    }
    out += line;
    out += '\n';
  });
  return out;
}

// What a group of GET /api/results/aggregate shares: every engine parameter but the seed, and
// the engine version (together a result's identity, less its seed). pressure, mu and gamma
// first, as the groups are ordered; then the others in the engine's order.
static const std::vector<std::string>& aggregate_grouped_by() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k(kGridAxes.begin(), kGridAxes.end());
    for (const ParamSpec& spec : protocol_param_specs())
      if (!is_swept(spec.key)) k.push_back(spec.key);
    k.push_back("engine_version");
    return k;
  }();
  return keys;
}

Json Service::aggregate_results(const ResultFilter& f) {
  if (f.sweep && !store_.sweep_exists(*f.sweep)) no_sweep(*f.sweep, "sweep");
  // Only the seed varies within a group (issue 15: without `sweep`, results of different
  // presets, N or frequencies at one (P, gamma, mu) were averaged as if they were seeds).
  // Real values equal to 9 significant digits are one value: a log range computed by two
  // sweeps may differ in the last bits. Integers compare exactly.
  const auto key_of = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.8e", v);
    return std::strtod(buf, nullptr);
  };
  // One component of a group's key: (0 absent | 1 number | 2 anything else, number, text).
  using Part = std::tuple<int, double, std::string>;
  const auto part_of = [&](const Json& v) -> Part {
    if (v.is_null()) return {0, 0.0, ""};
    if (v.is_number_integer()) return {1, v.get<double>(), ""};
    if (v.is_number()) return {1, key_of(v.get<double>()), ""};
    return {2, 0.0, v.dump()};
  };
  const std::vector<std::string>& grouped_by = aggregate_grouped_by();
  struct Group {
    double pressure = 0, mu = 0, gamma = 0;
    Json params;  // the first row's parameters less the seed
    std::string engine_version;
    std::vector<long long> seeds;
    std::array<std::vector<double>, kResultFieldCount> values;  // each measured field's, over seeds
  };
  std::map<std::vector<Part>, Group> groups;
  store_.for_each_result_with_params(f, [&](const ResultRecord& row, const std::string& params_json) {
    Json params = params_object(params_json), compared = params_with_defaults(params_json);
    params.erase("seed");
    compared.erase("seed");
    const double p = row.pressure, mu = row.mu, g = row.gamma;
    std::vector<Part> key;
    key.reserve(grouped_by.size() + 1);
    Json rest = params;  // any parameter the engine no longer names (an older job's) counts too
    for (const std::string& k : grouped_by) {
      if (k == "pressure") {
        key.push_back(part_of(p));
      } else if (k == "mu") {
        key.push_back(part_of(mu));
      } else if (k == "gamma") {
        key.push_back(part_of(g));
      } else if (k == "engine_version") {
        key.push_back(part_of(row.engine_version));
      } else {
        key.push_back(part_of(compared.contains(k) ? compared[k] : Json(nullptr)));
      }
      rest.erase(k);
    }
    if (!rest.empty()) key.push_back({2, 0.0, rest.dump()});
    // The group shows the first row's values (its key is rounded).
    auto [it, added] = groups.try_emplace(std::move(key));
    Group& grp = it->second;
    if (added) {
      grp.pressure = p;
      grp.mu = mu;
      grp.gamma = g;
      grp.params = std::move(params);
      grp.engine_version = row.engine_version;
    }
    grp.seeds.push_back(row.seed);
    const auto add = [&](std::vector<double>& to, const std::optional<double>& v) {
      if (v) to.push_back(*v);
    };
    for (std::size_t i = 0; i < kResultFieldCount; ++i) add(grp.values[i], row.values[i]);
  });
  const auto mean = [](const std::vector<double>& v) {
    if (v.empty()) return Json(nullptr);
    double s = 0;
    for (double x : v) s += x;
    return Json(s / static_cast<double>(v.size()));
  };
  Json out = Json::array();
  constexpr std::size_t kDeltaPhi = DILATANCY_RESULT_FIELD("delta_phi");
  constexpr std::size_t kDeltaPhiErr = DILATANCY_RESULT_FIELD("delta_phi_err");
  for (auto& [key, g] : groups) {
    const std::vector<double>& delta_phi = g.values[kDeltaPhi];
    const std::size_t n = delta_phi.size();
    Json sem = nullptr;
    if (n > 1) {
      const double m = mean(delta_phi).get<double>();
      double ss = 0;
      for (double x : delta_phi) ss += (x - m) * (x - m);
      sem = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
    }
    std::sort(g.seeds.begin(), g.seeds.end());
    // Each field's mean over the group's seeds; δφ's error is the between-seed one where there
    // are seeds to compare, else the one run's own.
    Json group = {{"pressure", g.pressure}, {"mu", g.mu}, {"gamma", g.gamma}, {"n", n}};
    for (std::size_t i = 0; i < kResultFieldCount; ++i) {
      group[kResultFields[i].name] = mean(g.values[i]);
      if (i == kDeltaPhiErr) {
        group["delta_phi_err"] = n > 1 ? sem : mean(g.values[i]);
        group["delta_phi_sem"] = sem;
      }
    }
    group["params"] = std::move(g.params);
    group["engine_version"] = g.engine_version;
    group["seeds"] = g.seeds;
    out.push_back(std::move(group));
  }
  return {{"groups", out}, {"total", out.size()}, {"grouped_by", grouped_by}};
}

std::string Service::snapshot(Id job) {
  if (!store_.job_exists(job)) no_job(job);
  auto s = store_.snapshot(job);
  if (!s) throw ApiError(404, "job " + std::to_string(job) + " has no snapshot (not done, or computed before snapshots were kept)", "id");
  return *s;
}

std::optional<Json> Service::claim(const Json& body) {
  const ObjectReader b(body, "", {"worker_id", "host", "engine_version", "remaining_s", "slurm_job", "checkpoints"});
  ClaimRequest q;
  q.worker_id = b.text("worker_id", 200);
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
  const bool checkpoints = b.optional_boolean("checkpoints").value_or(false);
  if (const Json* remaining = b.find("remaining_s")) {
    const Json& r = *remaining;
    if (!r.is_number() || !std::isfinite(r.get<double>()) || r.get<double>() < 0 || r.get<double>() > 1e9)
      throw InvalidParameter("remaining_s", "must be a number of seconds in [0, 1e9], got " + r.dump());
    // Only jobs that fit, with room for a slower node; nothing at all when too little is left.
    // A worker that checkpoints hands on what it cannot finish: any job, given some time.
    if (checkpoints) {
      if (r.get<double>() < kCheckpointingMinS) return std::nullopt;
    } else {
      const double fits = (r.get<double>() - kPilotMarginS) / kPilotSafetyFactor;
      if (fits <= 0) return std::nullopt;
      q.max_estimated_s = fits;
    }
  }
  auto c = store_.claim(q, config_.lease_s, now_seconds());
  if (!c) return std::nullopt;
  publish_changes(c->job_id, c->sweep_id);
  Json out{{"job", {{"id", c->job_id}, {"attempt", c->attempt}, {"params", Json::parse(c->params_json)}}},
           {"lease_s", config_.lease_s},
           {"heartbeat_s", config_.lease_s / 3}};
  if (const auto ck = store_.checkpoint(c->job_id, false)) out["checkpoint"] = checkpoint_json(c->job_id, *ck);
  return out;
}

Json Service::upload_checkpoint(Id job, const Json& body) {
  const ObjectReader b(body, "", {"worker_id", "attempt", "checkpoint"});
  const Hold h = hold_of(job, b);
  const Json* checkpoint = b.find("checkpoint");
  if (!checkpoint || !checkpoint->is_string())
    throw InvalidParameter("checkpoint", "is required: the checkpoint file in base64");
  const std::string& text = checkpoint->get_ref<const std::string&>();
  if (text.size() / 4 * 3 > kMaxCheckpointBytes)
    throw ApiError(413, "checkpoint: over " + std::to_string(kMaxCheckpointBytes >> 20) + " MiB", "checkpoint");
  const auto params_text = store_.job_params(job);
  if (!params_text) no_job(job);
  CheckpointRow row;
  ProtocolCheckpoint ck;
  try {
    row.data = base64_decode(text);
    ck = decode_checkpoint(row.data);
    check_resumable(ck, json::protocol_params_from_json(Json::parse(*params_text)));
  } catch (const CheckpointError& e) {
    throw InvalidParameter("checkpoint", std::string("refused: ") + e.what());
  }
  row.engine_version = ck.engine_version;
  row.step = ck.state.step;
  row.phase = phase_name(ck.cursor.phase);
  row.fraction = ck.cursor.progress_fraction;
  row.position = ck.where();
  row.created_at = now_seconds();
  Id sweep_id = 0;
  const HoldState s = store_.put_checkpoint(h, row, &sweep_id);
  if (s == HoldState::current) {
    publish_changes(job, sweep_id);
    return {{"stored", true}, {"bytes", row.data.size()}, {"position", row.position}};
  }
  return {{"stored", false}, {"reason", s == HoldState::cancelled ? "cancelled" : "lease lost"}};
}

std::string Service::checkpoint_file(Id job) {
  if (!store_.job_exists(job)) no_job(job);
  auto c = store_.checkpoint(job, true);
  if (!c) throw ApiError(404, "job " + std::to_string(job) + " has no checkpoint", "id");
  return std::move(c->data);
}

Json Service::heartbeat(Id job, const Json& body) {
  const ObjectReader b(body, "", {"worker_id", "attempt", "progress"});
  const Hold h = hold_of(job, b);
  const Json* reported = b.find("progress");
  const Json progress = reported ? progress_of(*reported) : Json::object();
  Id sweep_id = 0;
  const HoldState s = store_.heartbeat(h, progress.dump(), config_.lease_s, now_seconds(), &sweep_id);
  if (s == HoldState::current) {
    publish_changes(job, sweep_id);
    return {{"continue", true}};
  }
  if (!store_.job_exists(job)) no_job(job);
  return {{"continue", false}, {"reason", s == HoldState::cancelled ? "cancelled" : "lease lost"}};
}

Json Service::report_result(Id job, const Json& body) {
  const ObjectReader b(body, "", {"worker_id", "attempt", "result", "provenance", "snapshot"});
  const Hold h = hold_of(job, b);
  const Json& result = b.object("result");
  const Json& prov = b.object("provenance");
  auto j = store_.job_identity(job);
  if (!j) no_job(job);
  const ResultRecord row = result_row_of(*j, result, prov, b.find("snapshot"), h.worker_id, "");
  bool duplicate = false, found = false;
  const auto changed = store_.store_result(job, row, now_seconds(), &duplicate, &found);
  std::vector<Id> sweeps;
  for (const JobChange& c : changed) {
    publish_changes(c.job_id, c.sweep_id);
    sweeps.push_back(c.sweep_id);
  }
  // The checkpoints of the jobs it made done went in the same commit (Store::store_result).
  refine_after(sweeps);
  return {{"stored", true}, {"duplicate", duplicate}};
}

Json Service::report_failure(Id job, const Json& body) {
  const ObjectReader b(body, "", {"worker_id", "attempt", "error", "retryable"});
  const Hold h = hold_of(job, b);
  const Json& error = b.object("error");
  const bool retryable = b.boolean("retryable");
  std::string message = error.contains("error") && error["error"].is_string() ? error["error"].get<std::string>()
                                                                              : error.dump();
  if (message.size() > 2000) message.resize(2000);
  auto c = store_.fail(h, message, retryable, now_seconds());
  store_.prune_checkpoints();
  if (!c) {
    if (!store_.job_exists(job)) no_job(job);
    return {{"ignored", true}};
  }
  publish_changes(c->job_id, c->sweep_id);
  refine_after({c->sweep_id});
  return {{"ignored", false}};
}

Json Service::release(Id job, const Json& body) {
  auto c = store_.release(hold_of(job, ObjectReader(body, "", {"worker_id", "attempt"})));
  if (!c) {
    if (!store_.job_exists(job)) no_job(job);
    return {{"released", false}};
  }
  publish_changes(c->job_id, c->sweep_id);
  return {{"released", true}};
}

void Service::expire_leases() {
  const double now = now_seconds();
  // While the disk is full heartbeats are refused (503) and their workers run on: no lease
  // runs out until a whole lease has passed since the last write refused for want of space.
  if (now - sql::last_storage_full_at() < config_.lease_s) return;
  std::vector<Id> sweeps;
  for (const JobChange& c : store_.expire_leases(now)) {
    publish_changes(c.job_id, c.sweep_id);
    sweeps.push_back(c.sweep_id);
  }
  store_.prune_checkpoints();  // of jobs that failed at their last attempt
  refine_after(sweeps);
}

void Service::publish_changes(Id job_id, Id sweep_id) {
  if (auto e = store_.job_event(job_id)) events_.publish("job", to_json(*e));
  publish_sweep(sweep_id);
}

void Service::publish_sweep(Id sweep_id) { sweep_events_.changed(sweep_id); }

void Service::publish_sweep_now(Id sweep_id) {
  try {
    if (const auto s = summary(sweep_id, now_seconds())) events_.publish("sweep", sweep_event_json(*s));
  } catch (const std::exception& e) {
    // The change is stored; its event is lost, the next change or a reload shows it.
    log_line("sweep %lld: event not published: %s", static_cast<long long>(sweep_id), e.what());
  }
}

}  // namespace dilatancy::service
