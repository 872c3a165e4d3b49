#pragma once
// "Reproduce the paper" as one request (POST /api/campaigns, API.md "Campaigns"): a named grid
// of parts — the sweeps behind the paper's figures — on one preset and one set of engine
// parameters, expanded into one sweep's jobs. Jobs are identities like any sweep's, so a
// re-submitted or grown campaign (more seeds, a finer grid) reuses every stored result and
// runs only what is missing. Errors name the request's field ("parts[1].gamma[2]", "seeds").
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "goal_spec.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

struct CampaignSpec {
  std::string name;
  int priority = 0;
  bool dry_run = false;
  // The resolved request, stored as the sweep's spec under "campaign": kind, preset, params,
  // seeds (the list), parts with their value lists, and the base parameters ("fidelity").
  nlohmann::json definition;
  SweepSpec sweep;  // the union of the parts' jobs, each identity once, in part order
  std::optional<Goal> goal;  // an adaptive campaign's (goal_spec.hpp), kept in the spec as "goal"
};

CampaignSpec parse_campaign(const nlohmann::json& body);

// The paper's grid (section 2 and Figs. 2–4): P̂ ∈ {2e-3, 2e-4} × μ ∈ {0, 0.001, 0.01, 0.1, 0.2,
// 0.4, 1} × γ0,eff 1e-6 … 1 at 3 points a decade (Figs. 2, 3), and μ = 1 × P̂ ∈ {2e-5, 2e-4,
// 2e-3} over the same γ (Fig. 4); each with γ0,eff = 0, the unsheared controls.
nlohmann::json paper_campaign_parts();

}  // namespace dilatancy::service
