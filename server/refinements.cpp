// Adaptive sweeps (issue 18, API.md "Adaptive sweeps"): a sweep or campaign with a "goal" is
// refined by the server. Whenever none of its jobs is queued or running, the next round is
// planned (refinement.hpp) from every job's δφ and written with its jobs in one transaction
// (Store::add_round): the jobs go through the same queue, reuse and leases as any others.
#include <algorithm>
#include <cmath>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "log_line.hpp"
#include "records_json.hpp"
#include "refinement.hpp"
#include "refinement_json.hpp"
#include "service.hpp"
#include "spec_values.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

namespace {

// A round whose jobs were all stored results already ends at once; plan on, up to this many
// rounds in one call (each is its own transaction).
constexpr int kRoundsPerCall = 50;
// The budget assumes a new job costs at most this much more than the dearest one so far.
constexpr double kCostMargin = 1.2;

// The sweep body a refined point's jobs are made from: the spec's preset and params (a
// campaign's are under "campaign"), one pressure, μ and γ, and the seeds. parse_sweep makes the
// jobs, so they are validated and named exactly as the grid's.
Json point_body(const Json& spec, double pressure, double mu, double gamma, const std::vector<long long>& seeds) {
  const Json& base = spec.contains("campaign") ? spec["campaign"] : spec;
  Json body = {{"name", "refinement"},
               {"pressure", Json::array({pressure})},
               {"mu", Json::array({mu})},
               {"gamma", Json::array({gamma})},
               {"seeds", seeds}};
  if (base.contains("preset")) body["preset"] = base["preset"];
  if (base.contains("params")) body["params"] = base["params"];
  return body;
}

std::vector<long long> grid_seeds_of(const Json& spec) {
  if (spec.contains("campaign")) return seed_values(Json{{"seeds", spec["campaign"].value("seeds", Json(3))}});
  return seed_values(spec);
}

RefinementDecisionRecord record_of(const Decision& d) {
  RefinementDecisionRecord r;
  r.kind = d.kind == DecisionKind::gamma ? "gamma" : "seeds";
  r.pressure = d.pressure;
  r.mu = d.mu;
  r.gamma = d.gamma;
  r.seeds_json = Json(d.seeds).dump();
  r.jobs = d.jobs();
  r.reason = d.reason;
  if (!d.control_seeds.empty()) {
    r.reason += " (and the unsheared control of seed";
    r.reason += d.control_seeds.size() == 1 ? " " : "s ";
    for (std::size_t k = 0; k < d.control_seeds.size(); ++k)
      r.reason += (k ? ", " : "") + std::to_string(d.control_seeds[k]);
    r.reason += ")";
  }
  return r;
}

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

RefinementRoundRecord Service::initial_round(const SweepSpec& spec, double now) {
  RefinementRoundRecord round;
  round.round = 0;
  round.planned_at = now;
  round.estimated_cpu_s = spec.estimated_seconds;
  round.reason = "the initial grid: " + std::to_string(spec.jobs.size()) + " jobs";
  RefinementDecisionRecord grid;
  grid.kind = "grid";
  grid.seeds_json = Json(spec.seeds).dump();
  grid.jobs = static_cast<int>(spec.jobs.size());
  grid.reason = round.reason + ", seeds " + grid.seeds_json;
  round.decisions.push_back(grid);
  return round;
}

double Service::estimate_scale() {
  const Store::CostRatio measured = store_.recent_cost_ratio(kCalibrationResults);
  return measured.results >= kMinCalibrationResults ? measured.ratio : 1.0;
}

void Service::check_goal_budget(const SweepSpec& spec) {
  if (!spec.goal || !spec.goal->budget_cpu_s) return;
  const double scale = estimate_scale();
  // Only what is left to compute: a stored result costs the sweep nothing.
  std::vector<std::string> identities;
  for (const NewJob& j : spec.jobs) identities.push_back(j.identity);
  const std::vector<bool> stored = store_.stored(identities);
  double estimate = 0;
  std::size_t to_run = 0;
  for (std::size_t k = 0; k < spec.jobs.size(); ++k)
    if (!stored[k]) {
      estimate += spec.jobs[k].estimated_s * scale;
      ++to_run;
    }
  if (estimate > *spec.goal->budget_cpu_s)
    throw InvalidParameter("goal.budget_cpu_s", "must cover the initial grid: its " + std::to_string(to_run) +
                                                    " jobs to compute are estimated at " + number_text(estimate, 4) +
                                                    " CPU s, more than the budget of " +
                                                    number_text(*spec.goal->budget_cpu_s, 4));
}

void Service::refine(Id sweep) {
  std::lock_guard lock(refine_mutex_);
  for (int k = 0; k < kRoundsPerCall; ++k) {
    const auto last = store_.last_round(sweep);
    if (!last || last->outcome != "batch" || store_.unfinished_jobs(sweep) > 0) return;
    const RefinementFacts f = store_.refinement_facts(sweep);
    if (!f.last_round || f.active > 0) return;
    const Json spec = Json::parse(f.spec_json);
    const Goal goal = parse_goal(spec.at("goal"));
    const double now = now_seconds();

    RefinementRoundRecord round;
    round.round = f.last_round->round + 1;
    round.planned_at = now;
    round.spent_cpu_s = f.spent_cpu_s;
    Plan plan;
    if (f.cancelled > 0) {
      plan.outcome = RefinementOutcome::cancelled;
      plan.reason = "cancelled: " + std::to_string(f.cancelled) + " of the sweep's jobs were cancelled";
    } else {
      RefinementInput in;
      in.jobs = f.jobs;
      in.goal = goal;
      in.grid_seeds = grid_seeds_of(spec);
      in.round = round.round;
      in.spent_cpu_s = f.spent_cpu_s;
      if (f.computed > 0) {
        in.cost_per_job_s = kCostMargin * f.largest_job_cpu_s;
      } else {
        in.cost_per_job_s = f.mean_estimated_s * estimate_scale();
      }
      plan = plan_refinement(in);
    }
    round.outcome = to_string(plan.outcome);
    round.reason = plan.reason;
    round.estimated_cpu_s = plan.estimated_cpu_s;
    std::vector<NewJob> jobs;
    for (const Decision& d : plan.decisions) {
      round.decisions.push_back(record_of(d));
      for (const auto& [gamma, seeds] : {std::pair{d.gamma, d.seeds}, std::pair{0.0, d.control_seeds}}) {
        if (seeds.empty()) continue;
        SweepSpec point = parse_sweep(point_body(spec, d.pressure, d.mu, gamma, seeds));
        for (NewJob& j : point.jobs) jobs.push_back(std::move(j));
      }
    }
    const int added = store_.add_round(sweep, round, jobs, config_.max_attempts, now);
    if (added < 0) return;  // planned by another call meanwhile
    log_line("sweep %lld: refinement round %d: %s", static_cast<long long>(sweep), round.round, round.reason.c_str());
    publish_sweep(sweep);
    if (plan.outcome != RefinementOutcome::batch) return;
  }
}

void Service::resume_refinements() {
  for (Id sweep : store_.refining_sweeps()) {
    try {
      refine(sweep);
    } catch (const std::exception& e) {
      log_line("sweep %lld: refinement not planned: %s", static_cast<long long>(sweep), e.what());
    }
  }
}

// Whether a sweep refines itself: it has a round 0, written with the sweep or never. Asked at
// every result, so remembered: a thousand workers' results each taking the planner's lock to
// find a plain sweep has no goal held them up by seconds (issue 33).
bool Service::has_goal(Id sweep) {
  {
    std::lock_guard lock(goal_mutex_);
    if (const auto it = has_goal_.find(sweep); it != has_goal_.end()) return it->second;
  }
  const bool goal = store_.last_round(sweep).has_value();
  std::lock_guard lock(goal_mutex_);
  has_goal_[sweep] = goal;
  return goal;
}

void Service::refine_after(const std::vector<Id>& sweeps) {
  std::vector<Id> distinct = sweeps;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (Id sweep : distinct) {
    if (!has_goal(sweep)) continue;  // most sweeps: no lock, no query
    try {
      refine(sweep);
    } catch (const std::exception& e) {
      // The result is stored; the round is planned on the next periodic check.
      log_line("sweep %lld: refinement not planned: %s", static_cast<long long>(sweep), e.what());
    }
  }
}

std::optional<RefinementStatus> Service::refinement_status(Id sweep, const std::string& spec_json) {
  const auto last = store_.last_round(sweep);
  if (!last) return std::nullopt;
  RefinementStatus s;
  s.round = last->round;
  s.outcome = last->outcome;
  s.reason = last->reason;
  s.spent_cpu_s = store_.spent_cpu_s(sweep);
  const Json spec = Json::parse(spec_json, nullptr, false);
  if (spec.is_object() && spec.contains("goal")) s.budget_cpu_s = parse_goal(spec["goal"]).budget_cpu_s;
  return s;
}

// The curves read only the done jobs' δφ, and a done job stays done with its result: equal
// counts mean equal curves. Kept per sweep with the counts they were computed at, so that
// viewers polling a 10^5-job sweep do not each recompute every curve from every job (issue 33).
Json Service::refinement_curves(Id id, const JobCounts& counts, const Goal& goal) {
  {
    std::lock_guard lock(curves_mutex_);
    const auto it = curves_.find(id);
    if (it != curves_.end() && it->second.counts.by_state == counts.by_state) return it->second.curves;
  }
  Json curves = Json::array();
  for (const CurveFeatures& c : locate_features(store_.refinement_facts(id).jobs, goal)) curves.push_back(to_json(c));
  std::lock_guard lock(curves_mutex_);
  curves_[id] = {counts, curves};
  return curves;
}

Json Service::refinement(Id id) {
  const auto s = summary(id, now_seconds());
  if (!s) no_sweep(id);
  if (!s->refinement) throw ApiError(404, "sweep " + std::to_string(id) + " has no goal: it is not refined", "id");
  const Json spec = Json::parse(s->sweep.spec_json);
  const Goal goal = parse_goal(spec.at("goal"));
  Json out = refinement_status_json(*s->refinement);
  out["sweep_id"] = id;
  out["goal"] = to_json(goal);
  Json rounds = Json::array();
  for (const RefinementRoundRecord& r : store_.refinement_rounds(id)) {
    Json decisions = Json::array();
    for (const RefinementDecisionRecord& d : r.decisions)
      decisions.push_back({{"kind", d.kind},
                           {"pressure", optional_number(d.pressure)},
                           {"mu", optional_number(d.mu)},
                           {"gamma", optional_number(d.gamma)},
                           {"seeds", Json::parse(d.seeds_json)},
                           {"jobs", d.jobs},
                           {"reason", d.reason}});
    rounds.push_back({{"round", r.round},
                      {"planned_at", r.planned_at},
                      {"jobs", r.jobs},
                      {"estimated_cpu_s", r.estimated_cpu_s},
                      {"spent_cpu_s", r.spent_cpu_s},
                      {"outcome", r.outcome},
                      {"reason", r.reason},
                      {"decisions", decisions}});
  }
  out["rounds"] = rounds;
  out["curves"] = refinement_curves(id, s->sweep.jobs.counts, goal);
  return out;
}

}  // namespace dilatancy::service
