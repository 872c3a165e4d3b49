#pragma once
// The accuracy of a study's settings, measured (issue 7; API.md, "Studies"): for each reference
// point and knob, each setting's δφ against the knob's accurate end; each preset's δφ against
// the study's reference preset; with the statistical errors to judge the differences by, and
// the CPU and wall seconds each setting cost. The one place this is computed: the route
// GET /api/sweeps/{id}/study serves it, the page only plots it.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study_row.hpp"

namespace dilatancy::service {

// A difference counts as significant above this many combined standard errors (two-sided,
// about 95 % for a normal error).
inline constexpr double kSignificantZ = 2.0;

// rows: Store::study_rows of the sweep; study: the sweep's submitted "study" object.
nlohmann::json analyse_study(const std::vector<StudyRow>& rows, const nlohmann::json& study);

// The analysis's points as CSV (one line a point, a header first; numbers to 17 digits).
std::string study_csv(const nlohmann::json& analysis);

}  // namespace dilatancy::service
