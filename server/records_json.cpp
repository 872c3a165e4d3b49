#include "records_json.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

template <class T>
Json or_null(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}

Json state_json(JobState s) { return std::string(to_string(s)); }

// A JSON text the server stored (its own dump of a checked value), null when there is none.
Json parse_or_null(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  return Json::parse(*text, nullptr, /*allow_exceptions=*/false);
}

Json counts_json(const JobCounts& c) {
  Json out = Json::object();
  for (JobState s : kJobStates) out[std::string(to_string(s))] = c.of(s);
  return out;
}

}  // namespace

Json to_json(const SweepSummary& s) {
  const SweepRecord& r = s.sweep;
  Json out = {{"id", r.id},
          {"name", r.name},
          {"description", r.description},
          {"tags", Json::parse(r.tags_json, nullptr, /*allow_exceptions=*/false)},
          {"priority", r.priority},
          {"spec", Json::parse(r.spec_json)},
          {"created_at", r.created_at},
          {"counts", counts_json(r.jobs.counts)},
          {"total", r.jobs.counts.total()},
          {"reused", r.jobs.reused},
          {"progress", s.progress},
          {"eta_s", or_null(s.eta.seconds)},
          {"eta_basis", or_null(s.eta.basis)},
          {"estimated_job_s", or_null(r.estimated_job_s)},
          {"state", state_json(s.state)}};
  if (s.refinement) out["refinement"] = refinement_status_json(*s.refinement);
  return out;
}

Json refinement_status_json(const RefinementStatus& r) {
  return {{"round", r.round},
          {"state", r.refining() ? "refining" : "stopped"},
          {"outcome", r.outcome},
          {"reason", r.reason},
          {"spent_cpu_s", r.spent_cpu_s},
          {"budget_cpu_s", or_null(r.budget_cpu_s)}};
}

Json sweep_event_json(const SweepSummary& s) {
  Json out = {{"id", s.sweep.id},
              {"state", state_json(s.state)},
              {"counts", counts_json(s.sweep.jobs.counts)},
              {"progress", s.progress},
              {"eta_s", or_null(s.eta.seconds)}};
  if (s.refinement)
    out["refinement"] = {{"round", s.refinement->round},
                         {"state", s.refinement->refining() ? "refining" : "stopped"},
                         {"outcome", s.refinement->outcome}};
  return out;
}

Json to_json(const JobRecord& j) {
  return {{"id", j.id},
          {"sweep_id", j.sweep_id},
          {"state", state_json(j.state)},
          {"params", Json::parse(j.params_json)},
          {"identity", j.identity},
          {"pressure", j.pressure},
          {"gamma", j.gamma},
          {"mu", j.mu},
          {"seed", j.seed},
          {"attempts", j.attempts},
          {"max_attempts", j.max_attempts},
          {"worker_id", or_null(j.worker_id)},
          {"progress", parse_or_null(j.progress_json)},
          {"error", or_null(j.error)},
          {"reused", j.reused},
          {"created_at", j.created_at},
          {"started_at", or_null(j.started_at)},
          {"finished_at", or_null(j.finished_at)},
          {"host", or_null(j.host)},
          {"slurm_job", or_null(j.slurm_job)},
          {"estimated_s", or_null(j.estimated_s)}};
}

Json to_json(const JobWithResult& j, const std::optional<CheckpointRow>& checkpoint) {
  Json out = to_json(j.job);
  out["result"] = j.result_json ? Json::parse(*j.result_json) : Json(nullptr);
  out["provenance"] = nullptr;
  if (const auto& p = j.provenance)
    out["provenance"] = {{"engine_version", p->engine_version}, {"git_commit", p->git_commit},
                         {"build_type", p->build_type},         {"seed", p->seed},
                         {"host", p->host},                     {"worker_id", p->worker_id},
                         {"started_at", p->started_at},         {"finished_at", p->finished_at},
                         {"wall_time_s", p->wall_time_s},       {"computed_by_job", p->computed_by_job},
                         {"slurm_job", or_null(p->slurm_job)},  {"cpu_time_s", or_null(p->cpu_time_s)}};
  out["checkpoint"] = checkpoint ? checkpoint_json(j.job.id, *checkpoint) : Json();
  return out;
}

Json to_json(const JobPage& page, int limit, int offset) {
  Json jobs = Json::array();
  for (const JobRecord& j : page.jobs) jobs.push_back(to_json(j));
  return {{"jobs", std::move(jobs)}, {"total", page.total}, {"limit", limit}, {"offset", offset}};
}

Json to_json(const JobEventRecord& e) {
  return {{"id", e.id},
          {"sweep_id", e.sweep_id},
          {"state", state_json(e.state)},
          {"progress", parse_or_null(e.progress_json)},
          {"host", or_null(e.host)},
          {"slurm_job", or_null(e.slurm_job)}};
}

Json checkpoint_json(std::int64_t job, const CheckpointRow& c) {
  return {{"url", "/api/worker/jobs/" + std::to_string(job) + "/checkpoint"},
          {"bytes", c.bytes},
          {"step", c.step},
          {"phase", c.phase},
          {"fraction", or_null(c.fraction)},
          {"position", c.position},
          {"attempt", c.attempt},
          {"worker_id", c.worker_id},
          {"engine_version", c.engine_version},
          {"created_at", c.created_at}};
}

Json to_json(const ResultRecord& r) {
  Json out = {{"job_id", r.job_id}, {"sweep_id", r.sweep_id}, {"pressure", r.pressure},
              {"gamma", r.gamma},   {"mu", r.mu},             {"seed", r.seed}};
  for (std::size_t i = 0; i < kResultFieldCount; ++i) out[kResultFields[i].name] = or_null(r.values[i]);
  out["engine_version"] = r.engine_version;
  out["finished_at"] = r.finished_at;
  return out;
}

Json result_fields_json() {
  Json fields = Json::array();
  for (const ResultField& f : kResultFields)
    fields.push_back({{"name", f.name}, {"unit", f.unit}, {"meaning", f.meaning}, {"required", f.required}});
  return {{"fields", std::move(fields)}};
}

Json to_json(const ResultOrigin& o) {
  return {{"preset", o.preset},       {"git_commit", o.git_commit}, {"build_type", o.build_type},
          {"host", o.host},           {"worker_id", o.worker_id},   {"started_at", o.started_at},
          {"wall_time_s", o.wall_time_s}};
}

Json to_json(const ResultPage& page, int limit, int offset) {
  Json rows = Json::array();
  for (const ResultRecord& r : page.results) rows.push_back(to_json(r));
  const std::int64_t next = offset + static_cast<std::int64_t>(page.results.size());
  return {{"results", std::move(rows)},
          {"total", page.total},
          {"limit", limit},
          {"offset", offset},
          {"next_offset", next < page.total ? Json(next) : Json(nullptr)}};
}

}  // namespace dilatancy::service
