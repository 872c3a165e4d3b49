#pragma once
// The study form of a sweep (issue 7; API.md, "Studies"): around each reference point
// (pressure × mu × gamma of the sweep) vary one knob at a time over given values, the other
// parameters at the sweep's base (preset + params); optionally run named presets at every
// reference point. Expanded here into ordinary jobs, each tagged with the points it serves.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/params.hpp"
#include "store.hpp"
#include "study_knobs.hpp"

namespace dilatancy::service {

struct StudyReference {
  double pressure = 0, gamma = 0, mu = 0;
};

// Adds a job with parameters p (validated; errors name `field`) and returns its index among
// the sweep's jobs, the same index for a job already added.
using AddStudyJob = std::function<std::size_t(const ProtocolParams& p, const std::string& field)>;

// `study` is the request's "study" object: {"knobs": {KNOB: values, ...}, "presets": [names],
// "reference_preset": name}. Parameter knobs take an axis (a list, {"log"|"linear": [a, b, n]});
// "seeds" takes a count k (1 … k) or a list of counts, each count's point averaging seeds 1 … k.
std::vector<StudyTag> expand_study(const nlohmann::json& study, const ProtocolParams& base,
                                   const std::vector<StudyReference>& references, const AddStudyJob& add);

}  // namespace dilatancy::service
