#pragma once
// A sweep's state, progress and ETA (API.md, "GET /api/sweeps/{id}"): pure rules over the
// figures the store reads (sweep_record.hpp), so they are tested without a database or a server.
#include <functional>
#include <optional>
#include <string>

#include "job_state.hpp"
#include "sweep_record.hpp"

namespace dilatancy::service {

// From this many results of its own a sweep's ETA is scaled by its own jobs' times.
inline constexpr std::int64_t kEtaOwnJobs = 3;

// A sweep's state in its jobs' terms: running while some job runs, or some are queued and some
// finished; once none is left to run, failed if any failed, else cancelled if any was, else
// done (a sweep without jobs is done); queued otherwise.
JobState sweep_state(const JobCounts& counts);

// (finished jobs + Σ running fraction) / jobs; 1 for a sweep without jobs.
double sweep_progress(const SweepTally& jobs);

// The jobs still to run, in whole jobs: queued + running less the running ones' done fraction.
double jobs_left(const SweepTally& jobs);

struct Eta {
  std::optional<double> seconds;    // none when nothing says how long a job takes
  std::optional<std::string> basis;  // "own jobs", "preset cost", "cost model", "recent results", "running jobs"
};

// The seconds a sweep has left: 0 once no job is left; else the estimated seconds of the work
// left over the workers (at least one; never below the longest job left), scaled by what the
// sweep's own jobs, or before it has kEtaOwnJobs of them the server's recent ones, took
// against their estimates; for jobs without estimates, a mean time per job. `facts` is asked
// only while jobs are left (it costs the store queries). estimate_measured: the sweep's
// estimates are presets' measured costs (the basis is then "preset cost").
Eta sweep_eta(const SweepTally& jobs, bool estimate_measured, const std::function<EtaFacts()>& facts);

// An adaptive sweep's refinement (issue 18): its latest round, and what it has spent.
struct RefinementStatus {
  int round = 0;
  std::string outcome = "batch";  // batch: refining; else why it stopped
  std::string reason;
  double spent_cpu_s = 0;
  std::optional<double> budget_cpu_s;
  bool refining() const { return outcome == "batch"; }
};

// A sweep as GET /api/sweeps/{id} answers it: the record and what the rules make of it.
struct SweepSummary {
  SweepRecord sweep;
  JobState state = JobState::queued;
  double progress = 0;
  Eta eta;
  std::optional<RefinementStatus> refinement;  // a sweep with a goal
};

// A refining sweep with none of its jobs left is running still: its next round is planned
// when its last job ends (or, after a restart, at the next check).
void apply_refinement(SweepSummary& s, std::optional<RefinementStatus> refinement);

SweepSummary summarise(SweepRecord sweep, const std::function<EtaFacts()>& facts);

}  // namespace dilatancy::service
