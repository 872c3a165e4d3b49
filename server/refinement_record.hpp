#pragma once
// An adaptive sweep's rounds as the store keeps them (migration 007), and what planning the
// next round needs to read (refinement.hpp plans it; the service turns the plan into jobs).
#include <optional>
#include <string>
#include <vector>

#include "refinement.hpp"

namespace dilatancy::service {

struct RefinementDecisionRecord {
  std::string kind;  // "grid", "gamma" or "seeds"
  std::optional<double> pressure, mu, gamma;
  std::string seeds_json = "[]";  // a JSON array of the seeds run at (pressure, mu, gamma)
  int jobs = 0;
  std::string reason;
};

struct RefinementRoundRecord {
  int round = 0;
  double planned_at = 0;
  int jobs = 0;  // jobs the round added (as written: the store counts them)
  double estimated_cpu_s = 0, spent_cpu_s = 0;
  std::string outcome = "batch";  // refinement.hpp's RefinementOutcome, as text
  std::string reason;
  std::vector<RefinementDecisionRecord> decisions;
};

// Everything about a sweep the planner reads, in one transaction.
struct RefinementFacts {
  std::string spec_json;
  std::vector<RefinementJob> jobs;  // every job of the sweep
  int active = 0;                   // queued or running
  int cancelled = 0;
  // The results the sweep's own jobs computed (reused ones cost it nothing): how many, their
  // Σ and largest CPU seconds (wall seconds where a result has no CPU time).
  int computed = 0;
  double spent_cpu_s = 0, largest_job_cpu_s = 0;
  double mean_estimated_s = 0;  // the jobs' cost-model estimate
  std::optional<RefinementRoundRecord> last_round;  // without its decisions
};

}  // namespace dilatancy::service
