#pragma once
// One job of a study as the analysis reads it (study_analysis.hpp; the store's study_rows).
#include <cstdint>
#include <optional>
#include <string>

#include "job_state.hpp"

namespace dilatancy::service {

// A study point's job as stored, with its result when done (study_analysis.hpp).
struct StudyRow {
  int reference = 0;
  std::string knob;
  std::optional<double> value;
  std::string preset;
  std::int64_t job_id = 0;
  JobState state = JobState::queued;
  std::string params_json;
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  std::optional<double> delta_phi, delta_phi_err, cpu_time_s, wall_time_s;
};

}  // namespace dilatancy::service
