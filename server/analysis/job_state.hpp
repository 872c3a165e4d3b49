#pragma once
// Where a job stands, as a type (Optuna's TrialState). The names are those of the database's
// jobs.state column (schema/migrations/001_initial.sql) and of the JSON API, which keep them:
// to_string and parse_job_state are the one translation between the two.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace dilatancy::service {

enum class JobState { queued, running, done, failed, cancelled };

// Every state, in the order the API lists them ("counts", errors naming the allowed ones).
inline constexpr std::array<JobState, 5> kJobStates = {JobState::queued, JobState::running, JobState::done,
                                                       JobState::failed, JobState::cancelled};
inline constexpr std::array<std::string_view, 5> kJobStateNames = {"queued", "running", "done", "failed",
                                                                   "cancelled"};

constexpr std::size_t index_of(JobState s) { return static_cast<std::size_t>(s); }

constexpr std::string_view to_string(JobState s) { return kJobStateNames[index_of(s)]; }

// nullopt for any other text.
constexpr std::optional<JobState> parse_job_state(std::string_view text) {
  for (JobState s : kJobStates)
    if (to_string(s) == text) return s;
  return std::nullopt;
}

// Whether the job's run is over: no worker holds it and the queue will not hand it out. Only a
// retry (failed → queued) or its own late result (failed → done) moves a job on from one.
constexpr bool is_final(JobState s) {
  return s == JobState::done || s == JobState::failed || s == JobState::cancelled;
}

}  // namespace dilatancy::service
