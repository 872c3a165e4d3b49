#pragma once
// The paper's claims checked against measured results (Ishima & Hayakawa 2021, "Dilatancy of
// frictional granular materials under oscillatory shear with constant pressure", Secs. 3-4).
// The results are grouped into points (P̂, μ, γ0,eff) over seeds; each claim is a set of tests
// on those points with the BETWEEN-seed standard error (a run's own error is 3-250x smaller than
// the seed-to-seed scatter, so it cannot judge anything); each claim gets a verdict and the
// numbers that decided it. Pure (no store, no I/O; of the engine only its table of result
// fields) so a route, an offline report and the tests all run the same code.
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/result_fields.hpp"

namespace dilatancy::service {

// One finished job's measurement; NaN where missing (a failed measurement, an older engine).
struct ClaimResult {
  long long job_id = 0;
  double pressure = std::numeric_limits<double>::quiet_NaN();
  double gamma = std::numeric_limits<double>::quiet_NaN();
  double mu = std::numeric_limits<double>::quiet_NaN();
  long long seed = 0;
  double delta_phi = std::numeric_limits<double>::quiet_NaN();
  double delta_phi_err = std::numeric_limits<double>::quiet_NaN();  // the run's own error
  double phi0 = std::numeric_limits<double>::quiet_NaN();
  double storage_modulus = std::numeric_limits<double>::quiet_NaN();
  // The stroboscopic displacement (issue 31; engine stroboscopic.hpp): NaN from an older engine.
  double stroboscopic_msd = std::numeric_limits<double>::quiet_NaN();
  double irreversible_fraction = std::numeric_limits<double>::quiet_NaN();
};

// A job's row from its measured values, read through the table of result fields (a field the
// table lacks does not compile); a null value is NaN.
ClaimResult claim_result(long long job_id, double pressure, double gamma, double mu, long long seed,
                         const ResultValues& values);

struct ClaimOptions {
  double z = 2.0;     // significance: this many between-seed standard errors
  int min_seeds = 3;  // a point with fewer seeds decides nothing
};

// Groups the results by (pressure, mu, gamma) (values equal to 9 significant digits are one
// group; the same seed twice in a group is one sample), evaluates the ten claims and returns
// the analysis as JSON:
//   {"z", "min_seeds", "method",
//    "points": [{"pressure", "mu", "gamma", "seeds", "delta_phi", "delta_phi_se", "delta_phi_sd",
//                "delta_phi_err", "storage_modulus", "storage_modulus_se", "storage_modulus_seeds",
//                "phi0", "stroboscopic_msd", "stroboscopic_msd_se", "stroboscopic_msd_seeds",
//                "irreversible_fraction", "job_ids"}],          sorted by pressure, mu, gamma
//    "delta_phi_max": [{"pressure", "mu", "gamma", "delta_phi", "delta_phi_se", "seeds",
//                       "complete", "job_ids"}],                one per (P̂, μ)
//    "critical_strains": [{"pressure", "mu", "gamma_c", "gamma_c_bracket", "gamma_c_note",
//                          "gamma_s", "gamma_s_bracket", "gamma_s_note",
//                          "storage_modulus_plateau", "gamma_y", "gamma_y_bracket",
//                          "gamma_y_note", "stroboscopic_floor"}],  one per (P̂, μ)
//    "claims": [{"id", "statement", "verdict", "test", "reason",  ids 1..10
//                "checks": [{"verdict", "text"}],                  what was tested, one line each
//                "evidence": [{"pressure", "mu", "gamma", "delta_phi", "delta_phi_se", "seeds",
//                              "storage_modulus", "storage_modulus_se", "job_ids", "role"}],
//                claim 5: "parts": [{"part": "a".."d", "statement", "verdict", "reason", "checks"}],
//                claim 7, when computed: "slopes": {"gamma_s", "gamma_c", "pressures"},
//                claim 9: "onsets": [{"pressure", "gamma_c", "decades_from_paper"}],
//                claim 10: "strains": [{"pressure", "gamma_c", "gamma_s", "gamma_y"}]}]}
// Numbers are numbers; NaN and undefined values are null. verdict: "holds", "fails" or
// "not enough data". Throws std::invalid_argument unless z is finite and positive and
// min_seeds >= 2 (a between-seed standard error needs two seeds).
nlohmann::json analyse_claims(const std::vector<ClaimResult>& results, const ClaimOptions& options = {});

}  // namespace dilatancy::service
