#pragma once
// A sweep request (POST /api/sweeps, API.md): parsed strictly, expanded into jobs, every job's
// parameters validated by the engine's own rules. Errors are InvalidParameter naming the path
// of the offending value in the request ("gamma[2]", "gamma.log", "params.dt", "preset").
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/params.hpp"
#include "goal_spec.hpp"
#include "store.hpp"

namespace dilatancy::service {

inline constexpr std::size_t kMaxJobsPerSweep = 100000;
inline constexpr int kMaxAxisPoints = 10000;
inline constexpr int kMaxPriority = 1000000;

inline constexpr std::size_t kMaxDescription = 10000;
inline constexpr std::size_t kMaxTags = 32;

// A sweep's notes: `description` (a string of at most 10000 characters) and `tags` (at most 32
// distinct labels of 1 to 64 characters, letters, digits and . _ : + - /, starting with a letter
// or digit). Each optional; throws InvalidParameter naming the field.
struct SweepNotes {
  std::optional<std::string> description;
  std::optional<std::vector<std::string>> tags;
};
SweepNotes parse_notes(const nlohmann::json& body);

struct SweepSpec {
  std::string name;
  int priority = 0;
  SweepNotes notes;
  std::vector<NewJob> jobs;  // the product of the axes and seeds, duplicates dropped
  std::vector<StudyTag> study;  // a study's points (empty for an ordinary sweep)
  std::optional<Goal> goal;     // an adaptive sweep's (goal_spec.hpp): the grid is its round 0
  std::vector<long long> seeds;  // the grid's seeds (a study's: none)
  // Σ estimate_cost(job).seconds over the jobs, and whether every one was a measured cost.
  double estimated_seconds = 0;
  bool estimate_measured = true;
};

SweepSpec parse_sweep(const nlohmann::json& body);

// The grid's seeds as a sweep body gives them ("seeds": k or a list; none: seed 1).
std::vector<long long> seed_values(const nlohmann::json& body);

// A job's identity: the engine version and its canonical parameters (every ParamSpec key),
// so a default that changes between versions never reuses a stale result.
std::string job_identity(const ProtocolParams& p);
// A stored job's parameters made whole: the parameters added after it was stored, absent from
// its text, at the default it ran with (so it groups and prints with the jobs made since).
void fill_later_params(nlohmann::json& params);
std::string canonical_params(const ProtocolParams& p);
// A job's estimated seconds on one core (dilatancy::estimate_cost): the one place the service
// asks the cost model, when a job is created (or, for older rows, when the server starts).
double estimated_seconds(const ProtocolParams& p);

}  // namespace dilatancy::service
