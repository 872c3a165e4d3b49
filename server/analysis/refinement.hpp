#pragma once
// Sweeps that refine themselves (issue 18, API.md "Adaptive sweeps"): given every job of a
// sweep with a goal (goal.hpp) and the δφ of those done, what to run next and why. Pure
// (the standard library only: no store, no JSON, no clock), so the server, the tests on
// synthetic δφ(γ) and any offline replay plan alike.
//
// A curve is one (P̂, μ); its points are its γ0,eff > 0 over seeds (γ0,eff = 0 jobs are the
// unsheared controls: each seed added to a curve that has them gets its control too). Every
// test uses the between-seed standard error se = sd/√n (n ≥ 2), as the claims checker does
// (analysis/paper_claims.hpp): a run's own error is 3–250× smaller than the seed-to-seed scatter.
//
// Each round, in this order of priority:
//  1. γ_c, the onset of dilatancy, bracketed as the claims checker brackets it: the smallest γ
//     from which on δφ is significantly negative (mean + z se < 0) at every larger γ, and the
//     grid point below it. A bracket wider than the resolution gets its geometric midpoint.
//  2. Any other pair of neighbours whose δφ differ in sign beyond their errors (each |mean| >
//     z se and above the floor: the goal's delta_phi_error, else 1 % of the curve's largest
//     |δφ|, so 1e-7 wiggles of an unsheared-like packing are zero) gets its midpoint.
//  3. δφ_max, the largest mean, when significantly positive: the gaps to its neighbours wider
//     than the resolution get their midpoints.
//  4. Points whose se exceeds delta_phi_error get seeds: as many as sd²/target² asks, at most
//     doubling a point's seeds in one round, up to max_seeds.
// Midpoints are rounded to 4 significant digits. Inserted points run the grid's seeds. Within
// the budget, decisions are taken in that order while their estimated cost fits.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "goal.hpp"

namespace dilatancy::service {

// One job of the sweep, as planning sees it.
struct RefinementJob {
  double pressure = 0, mu = 0, gamma = 0;
  long long seed = 0;
  bool finished = false;              // done, failed or cancelled
  std::optional<double> delta_phi;    // a done job's δφ (none: failed, or not finite)
};

struct RefinementInput {
  std::vector<RefinementJob> jobs;
  Goal goal;
  std::vector<long long> grid_seeds;  // the initial grid's seeds: every inserted point runs these
  int round = 1;                      // the round to plan (the initial grid is round 0)
  double spent_cpu_s = 0;             // on the sweep's computed results so far
  double cost_per_job_s = 0;          // what one new job is expected to cost, for the budget
};

enum class DecisionKind { gamma, seeds };

struct Decision {
  DecisionKind kind = DecisionKind::gamma;
  double pressure = 0, mu = 0, gamma = 0;
  std::vector<long long> seeds;          // at (pressure, mu, gamma)
  std::vector<long long> control_seeds;  // their γ0,eff = 0 controls, where the curve has controls
  std::string reason;
  int jobs() const { return static_cast<int>(seeds.size() + control_seeds.size()); }
};

enum class RefinementOutcome { batch, goal, budget, cap, cancelled };
const char* to_string(RefinementOutcome o);  // "batch", "goal", "budget", "cap", "cancelled"

struct Plan {
  RefinementOutcome outcome = RefinementOutcome::goal;
  std::string reason;
  std::vector<Decision> decisions;  // the batch (empty unless outcome is batch)
  double estimated_cpu_s = 0;       // of the batch
};

Plan plan_refinement(const RefinementInput& in);

// Where a curve's features stand: the answer the sweep is after, and what the page draws.
struct CurveFeatures {
  double pressure = 0, mu = 0;
  int points = 0;  // γ0,eff > 0 points with at least 2 seeds
  std::optional<std::pair<double, double>> gamma_c_bracket;  // [grid point below, γ_c]
  bool gamma_c_resolved = false;  // bracket within the resolution
  std::string gamma_c_note;       // why there is no bracket, or where it stands
  std::optional<double> peak_gamma, delta_phi_max, delta_phi_max_se;
  std::optional<std::pair<double, double>> peak_bracket;  // its neighbours (itself at an edge)
  bool peak_resolved = false;
  std::string peak_note;
};

// One per curve, in (pressure, mu) order. `goal` gives z, the floor and the resolution (none:
// nothing counts as resolved).
std::vector<CurveFeatures> locate_features(const std::vector<RefinementJob>& jobs, const Goal& goal);

// The geometric midpoint of a and b rounded to 4 significant digits.
double log_midpoint(double a, double b);

}  // namespace dilatancy::service
