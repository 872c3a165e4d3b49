#include "sweep_status.hpp"

#include <algorithm>
#include <cmath>

namespace dilatancy::service {

JobState sweep_state(const JobCounts& c) {
  const std::int64_t queued = c.of(JobState::queued), running = c.of(JobState::running);
  const std::int64_t failed = c.of(JobState::failed), cancelled = c.of(JobState::cancelled);
  const std::int64_t finished = c.of(JobState::done) + failed + cancelled;
  if (queued + running == 0) return failed > 0 ? JobState::failed : cancelled > 0 ? JobState::cancelled : JobState::done;
  if (running > 0 || finished > 0) return JobState::running;
  return JobState::queued;
}

double sweep_progress(const SweepTally& jobs) {
  const JobCounts& c = jobs.counts;
  const std::int64_t total = c.total();
  if (total == 0) return 1.0;
  const std::int64_t finished = c.of(JobState::done) + c.of(JobState::failed) + c.of(JobState::cancelled);
  return (static_cast<double>(finished) + jobs.running_fraction) / static_cast<double>(total);
}

double jobs_left(const SweepTally& jobs) {
  return static_cast<double>(jobs.counts.of(JobState::queued) + jobs.counts.of(JobState::running)) -
         jobs.running_fraction;
}

Eta sweep_eta(const SweepTally& jobs, bool estimate_measured, const std::function<EtaFacts()>& facts) {
  const double remaining = jobs_left(jobs);
  if (remaining <= 0) return {0.0, std::nullopt};
  const EtaFacts f = facts();
  const double workers = std::max<double>(1.0, static_cast<double>(f.workers));
  const double parallel = std::min(workers, std::ceil(remaining));

  // Each job carries its estimated CPU seconds (a preset's measured cost, or the cost model),
  // so the work left is weighted by job: a study's jobs differ 500-fold. The estimates are for
  // the development machine; wall times measured here (load and speed included) scale them.
  const bool all_estimated = f.left > 0 && f.left == f.left_estimated;
  if (all_estimated && f.left_estimated_s > 0) {
    Eta eta{std::nullopt, estimate_measured ? "preset cost" : "cost model"};
    double scale = 1;
    if (f.own >= kEtaOwnJobs && f.own_estimated == f.own && f.own_estimated_s > 0 && f.own_wall_s > 0) {
      scale = f.own_wall_s / f.own_estimated_s;
      eta.basis = "own jobs";
    } else if (f.recent_estimated >= kEtaOwnJobs) {
      scale = f.recent_wall_ratio;
      eta.basis = "recent results";
    }
    eta.seconds = std::max(f.left_estimated_s / parallel, f.longest_left_s) * scale;
    return eta;
  }
  // Jobs that predate the estimates: a mean time per job, the sweep's own, the server's
  // recent results', or what the running jobs' progress says.
  Eta eta;
  double per_job = 0;
  if (f.own_mean_wall_s > 0) {
    per_job = f.own_mean_wall_s;
    eta.basis = "own jobs";
  } else if (f.recent_mean_wall_s > 0) {
    per_job = f.recent_mean_wall_s;
    eta.basis = "recent results";
  } else if (jobs.running_s_per_job > 0) {
    per_job = jobs.running_s_per_job;
    eta.basis = "running jobs";
  }
  if (per_job > 0) eta.seconds = remaining * per_job / parallel;
  return eta;
}

SweepSummary summarise(SweepRecord sweep, const std::function<EtaFacts()>& facts) {
  SweepSummary s;
  s.state = sweep_state(sweep.jobs.counts);
  s.progress = sweep_progress(sweep.jobs);
  s.eta = sweep_eta(sweep.jobs, sweep.estimate_measured, facts);
  s.sweep = std::move(sweep);
  return s;
}

void apply_refinement(SweepSummary& s, std::optional<RefinementStatus> refinement) {
  s.refinement = std::move(refinement);
  if (s.refinement && s.refinement->refining() && s.state != JobState::queued) s.state = JobState::running;
}

}  // namespace dilatancy::service
