#pragma once
// A sweep as the store reads it back (Optuna's FrozenTrial): its row, and how its jobs stand.
// Plain values; the rules that judge them are sweep_status.hpp's, the JSON records_json.hpp's.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "job_state.hpp"

namespace dilatancy::service {

// How many of a sweep's jobs are in each state.
struct JobCounts {
  std::array<std::int64_t, kJobStates.size()> by_state{};

  std::int64_t of(JobState s) const { return by_state[index_of(s)]; }
  std::int64_t& of(JobState s) { return by_state[index_of(s)]; }
  std::int64_t total() const {
    std::int64_t n = 0;
    for (std::int64_t k : by_state) n += k;
    return n;
  }
};

// A sweep's jobs at one moment: the counts, and how far its running jobs have come.
struct SweepTally {
  JobCounts counts;
  std::int64_t reused = 0;       // jobs linked to a result computed before the sweep asked for it
  double running_fraction = 0;   // Σ over running jobs of progress.fraction, each within [0, 1]
  // The mean over running jobs past 2 % of (now − started_at) / fraction: their seconds per
  // whole job; 0 when none is that far.
  double running_s_per_job = 0;
};

struct SweepRecord {
  std::int64_t id = 0;
  std::string name, description;
  std::string tags_json = "[]";  // a JSON array of strings
  std::int64_t priority = 0;
  std::string spec_json;         // the submitted body
  double created_at = 0;
  std::optional<double> estimated_job_s;  // estimated seconds per job at submission
  bool estimate_measured = false;         // every job's estimate was a preset's measured cost
  SweepTally jobs;
};

// What the store knows of the work a sweep has left, for its ETA (sweep_eta).
struct EtaFacts {
  std::int64_t workers = 0;  // workers seen within one lease
  // The queued and running jobs: how many, how many carry an estimate, Σ estimated seconds
  // times the fraction not done yet, and the largest estimate.
  std::int64_t left = 0, left_estimated = 0;
  double left_estimated_s = 0, longest_left_s = 0;
  // The sweep's own last 50 results: how many, how many of their jobs carry an estimate, and
  // their mean and Σ wall seconds, Σ estimated seconds.
  std::int64_t own = 0, own_estimated = 0;
  double own_mean_wall_s = 0, own_wall_s = 0, own_estimated_s = 0;
  // The server's last 50 results of any sweep: how many of those carrying both a wall time and
  // an estimate, Σ wall over Σ estimated seconds (1 when none), and the mean wall seconds of
  // the last 50 whatever they carry (0 when none).
  std::int64_t recent_estimated = 0;
  double recent_wall_ratio = 1, recent_mean_wall_s = 0;
};

}  // namespace dilatancy::service
