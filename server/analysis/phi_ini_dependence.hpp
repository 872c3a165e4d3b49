#pragma once
// The φ_ini dependence the paper defers ("will be reported elsewhere", Sec. 2; issue 29): the
// campaigns that are alike but for φ_ini — the same fidelity otherwise, the same seeds, the same
// grid — put side by side: per (P̂, μ), δφ_max (the claims checker's, analysis/paper_claims.hpp) and φ0 against
// φ_ini, each with its between-seed standard error. Pure (no store, no I/O), as paper_claims.hpp.
#include <nlohmann/json.hpp>
#include <vector>

#include "paper_claims.hpp"

namespace dilatancy::service {

// One campaign's results: `rows` the sheared ones (γ0,eff > 0, under the report's φ0 reading),
// `controls` the unsheared ones (γ0,eff = 0), which carry φ0 too.
struct PhiIniCampaign {
  long long id = 0;
  double phi_ini = 0;
  std::vector<ClaimResult> rows, controls;
};

// What makes two campaigns comparable: a campaign's definition (campaign_spec.hpp) without its
// φ_ini (in "fidelity" and "params") and without the parts' figure labels. Two campaigns whose
// shapes are equal differ in φ_ini alone.
nlohmann::json campaign_shape(const nlohmann::json& definition);

// {"campaigns": [{"id", "phi_ini"}],                     sorted by phi_ini
//  "curves": [{"pressure", "mu",                          one per (P̂, μ), sorted
//              "points": [{"phi_ini", "campaign_id",      one per campaign that has the curve
//                          "delta_phi_max", "delta_phi_max_se", "gamma", "seeds", "complete",
//                          "phi0", "phi0_se", "phi0_seeds"}]}]}
// φ0: the mean over seeds of each seed's relaxed φ0 (the same packing at every γ0,eff of a seed,
// controls included), its error the between-seed standard error (null below two seeds).
// Campaigns with the same φ_ini: the first given is kept. NaN and undefined values are null.
nlohmann::json phi_ini_dependence(const std::vector<PhiIniCampaign>& campaigns, const ClaimOptions& options = {});

}  // namespace dilatancy::service
