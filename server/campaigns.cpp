// Campaigns (API.md "Campaigns", issue 14): "reproduce the paper" as one request, and its report
// — the claims checker (analysis/paper_claims.hpp) run on the campaign's stored results, with the fidelity,
// the cost and the data of the paper's figures.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "api_error.hpp"
#include "campaign_spec.hpp"
#include "paper_claims.hpp"
#include "engine_json.hpp"
#include "phi_ini_dependence.hpp"
#include "sweep_spec.hpp"
#include "records_json.hpp"
#include "service.hpp"

namespace dilatancy::service {

namespace {

// A sweep summary's spec holds {"name", "campaign": definition} for a campaign.
bool is_campaign(const Json& summary) {
  return summary.contains("spec") && summary["spec"].is_object() && summary["spec"].contains("campaign");
}

// A campaign's results for its report: the sheared rows under the φ0 reading ("relaxed": δφ as
// stored; "unsheared": less the drift of the unsheared control of the same P̂, μ and seed, rows
// without one left out and counted) and the controls (γ0,eff = 0: the same packing, the same
// bits up to the shear, run the same cycles without shear).
struct CampaignRows {
  std::vector<ClaimResult> rows, controls;
  std::size_t without_control = 0;
};

CampaignRows campaign_rows(Store& store, Id id, const std::string& phi0) {
  CampaignRows out;
  ResultFilter filter;
  filter.sweep = id;
  store.for_each_result(filter, [&](const ResultRecord& r) {
    const ClaimResult row = claim_result(r.job_id, r.pressure, r.gamma, r.mu, r.seed, r.values);
    (row.gamma == 0 ? out.controls : out.rows).push_back(row);
  });
  if (phi0 == "unsheared") {
    std::map<std::tuple<double, double, long long>, double> drift;
    for (const ClaimResult& c : out.controls) drift[{c.pressure, c.mu, c.seed}] = c.delta_phi;
    std::vector<ClaimResult> kept;
    for (ClaimResult r : out.rows) {
      const auto it = drift.find({r.pressure, r.mu, r.seed});
      if (it == drift.end()) {
        ++out.without_control;
        continue;
      }
      r.delta_phi -= it->second;
      kept.push_back(r);
    }
    out.rows = std::move(kept);
  }
  return out;
}

// The definition with the parameters a later engine added, at their defaults, so that an
// older campaign compares equal to a newer one of the same settings.
Json filled_shape(const Json& definition) {
  Json shape = campaign_shape(definition);
  if (shape.contains("fidelity")) fill_later_params(shape["fidelity"]);
  return shape;
}

double phi_ini_of(const Json& definition) {
  const Json& f = definition["fidelity"];
  return f.contains("phi_ini") && f["phi_ini"].is_number() ? f["phi_ini"].get<double>() : ProtocolParams{}.phi_ini;
}

}  // namespace

Json Service::submit_campaign(const Json& body, bool* created) {
  const CampaignSpec c = parse_campaign(body);
  check_goal_budget(c.sweep);
  std::vector<std::string> identities;
  identities.reserve(c.sweep.jobs.size());
  for (const NewJob& j : c.sweep.jobs) identities.push_back(j.identity);
  const std::vector<bool> stored = store_.stored(identities);
  const int reused = static_cast<int>(std::count(stored.begin(), stored.end(), true));
  // The estimate of what is left to run: the jobs without a stored result, spread over the
  // workers seen within one lease (at least one), never less than the longest of them.
  double cpu_s = 0, longest = 0;
  for (std::size_t k = 0; k < c.sweep.jobs.size(); ++k) {
    if (stored[k]) continue;
    cpu_s += c.sweep.jobs[k].estimated_s;
    longest = std::max(longest, c.sweep.jobs[k].estimated_s);
  }
  // The cost model is calibrated on one machine; once this server has computed a few results,
  // scale it by what they took here against their estimates (the ETA's own-jobs rule).
  const Store::CostRatio measured = store_.recent_cost_ratio(kCalibrationResults);
  const bool calibrated = measured.results >= kMinCalibrationResults;
  if (calibrated) {
    cpu_s *= measured.ratio;
    longest *= measured.ratio;
  }
  const int workers = std::max(1, store_.active_workers(now_seconds(), config_.lease_s));
  const int to_run = static_cast<int>(c.sweep.jobs.size()) - reused;
  Json out = {{"jobs", c.sweep.jobs.size()},
              {"reused", reused},
              {"to_run", to_run},
              {"estimated_cpu_s", cpu_s},
              {"estimated_wall_s", to_run == 0 ? 0.0 : std::max(cpu_s / workers, longest)},
              {"workers", workers},
              {"estimate_measured", c.sweep.estimate_measured},
              {"estimate_basis", calibrated ? "the estimates scaled by " + std::to_string(measured.ratio).substr(0, 5) +
                                                  ", CPU time over estimate of this server's last " +
                                                  std::to_string(measured.results) + " results"
                                            : std::string(c.sweep.estimate_measured ? "measured preset costs" : "the cost model")},
              {"estimate_scale", calibrated ? measured.ratio : 1.0}};
  *created = !c.dry_run;
  if (c.dry_run) {
    out["dry_run"] = true;
    return out;
  }
  const double per_job = c.sweep.jobs.empty() ? 0 : c.sweep.estimated_seconds / static_cast<double>(c.sweep.jobs.size());
  Json spec = {{"name", c.name}, {"campaign", c.definition}};
  if (c.goal) spec["goal"] = body["goal"];  // as given: parse_goal reads it again
  const double now = now_seconds();
  const RefinementRoundRecord first = initial_round(c.sweep, now);
  const SweepCreated s = store_.create_sweep(c.name, c.priority, spec.dump(), c.sweep.jobs, config_.max_attempts, now,
                                             per_job, c.sweep.estimate_measured, {}, "", "[]", c.goal ? &first : nullptr);
  publish_sweep(s.id);
  if (c.goal) refine_after({s.id});
  out["id"] = s.id;
  out["reused"] = s.reused;  // as created: a result may have landed since the count
  out["to_run"] = s.jobs - s.reused;
  out["url"] = "/api/campaigns/" + std::to_string(s.id);
  out["report_url"] = "/api/campaigns/" + std::to_string(s.id) + "/report";
  return out;
}

Json Service::campaigns() {
  Json list = Json::array();
  const double now = now_seconds();
  for (Id id : store_.sweep_ids())
    if (const auto s = summary(id, now)) {
      Json summary_json = to_json(*s);
      if (is_campaign(summary_json)) list.push_back(std::move(summary_json));
    }
  return {{"campaigns", list}};
}

Json Service::campaign(Id id) {
  const auto s = summary(id, now_seconds());
  if (!s) no_sweep(id);
  Json out = to_json(*s);
  if (!is_campaign(out)) throw ApiError(404, "sweep " + std::to_string(id) + " is no campaign", "id");
  return out;
}

Json Service::campaign_report(Id id, const std::string& phi0) {
  const Json summary = campaign(id);
  const Json& definition = summary["spec"]["campaign"];
  const CampaignRows mine = campaign_rows(store_, id, phi0);
  std::vector<ClaimResult> rows = mine.rows;
  const std::vector<ClaimResult>& controls = mine.controls;
  const std::size_t without_control = mine.without_control;
  Json report = analyse_claims(rows);
  Json control_points = analyse_claims(controls)["points"];
  report["phi0_reading"] = {{"phi0", phi0},
                            {"controls", control_points},
                            {"results_without_control", without_control}};

  // Fig. 1: the final snapshot of one run — the highest pressure, μ nearest 1, γ0,eff nearest
  // 1e-2 (a sheared but not fluidised packing), the lowest seed.
  std::vector<const ClaimResult*> order;
  for (const ClaimResult& r : rows) order.push_back(&r);
  const auto rank = [](const ClaimResult* r) {
    return std::make_tuple(-r->pressure, std::fabs(r->mu - 1.0),
                           r->gamma > 0 ? std::fabs(std::log10(r->gamma) + 2.0) : 1e9, r->seed, r->job_id);
  };
  std::sort(order.begin(), order.end(), [&](auto* a, auto* b) { return rank(a) < rank(b); });
  Json snapshot_job = nullptr;
  for (std::size_t k = 0; k < order.size() && k < 20; ++k)
    if (store_.has_snapshot(order[k]->job_id)) {
      snapshot_job = order[k]->job_id;
      break;
    }

  const Json& f = definition["fidelity"];
  Json fidelity = {{"preset", definition["preset"]}, {"seeds", definition["seeds"]}};
  for (const char* key : {"n", "frequency", "dt", "transient_cycles", "measured_cycles", "phi_ini", "phi_ini_region",
                          "growth_friction", "relax_friction", "relax_min_steps", "damping_velocity", "slip_rule", "pressure_ramp_steps",
                          "wall_damping", "normal_law", "youngs_modulus", "poisson_ratio", "hertz_damping",
                          "hertz_x_gamma"})
    fidelity[key] = f.contains(key) ? f[key] : Json(nullptr);
  const Store::SweepCost cost = store_.sweep_cost(id);

  Json campaign = {{"definition", definition}};
  for (const char* key : {"id", "name", "state", "created_at", "counts", "total", "reused", "progress", "eta_s"})
    campaign[key] = summary[key];
  // This campaign's siblings: every stored campaign alike but for φ_ini (this one first, then
  // the newest of each other φ_ini).
  {
    std::vector<PhiIniCampaign> siblings;
    siblings.push_back({id, phi_ini_of(definition), rows, controls});
    const Json shape = filled_shape(definition);
    const double now = now_seconds();
    for (Id other : store_.sweep_ids()) {
      if (other == id) continue;
      const auto s = store_.sweep(other, now);
      if (!s) continue;
      const Json spec = Json::parse(s->spec_json, nullptr, false);
      if (!spec.is_object() || !spec.contains("campaign") || filled_shape(spec["campaign"]) != shape) continue;
      CampaignRows theirs = campaign_rows(store_, other, phi0);
      siblings.push_back({other, phi_ini_of(spec["campaign"]), std::move(theirs.rows), std::move(theirs.controls)});
    }
    report["phi_ini_dependence"] = phi_ini_dependence(siblings);
  }
  report["campaign"] = campaign;
  report["fidelity"] = fidelity;
  report["cost"] = {{"results", cost.results}, {"cpu_s", cost.cpu_s}, {"wall_s", cost.wall_s}};
  report["snapshot_job_id"] = snapshot_job;
  report["engine"] = json::engine_json();
  return report;
}

}  // namespace dilatancy::service
