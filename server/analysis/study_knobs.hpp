#pragma once
// What a study varies (issue 7; API.md, "Studies"): the knobs and which end of each is the
// accurate one, and the preset the others are measured against. Shared by the study's
// expansion (study_spec.hpp) and its analysis (study_analysis.hpp).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace dilatancy::service {

// The knobs a study varies, and which end of each is the accurate one (the reference of the
// knob's errors): the smallest dt and Ω/2π, the largest N, cycle counts and number of seeds.
struct StudyKnob {
  const char* name;
  bool accurate_is_smallest;
};
const std::vector<StudyKnob>& study_knobs();
const StudyKnob* find_study_knob(std::string_view name);

// The preset the others' errors are measured against: "reference_preset", else "paper" when
// listed, else the last listed; nullopt when the study lists no presets.
std::optional<std::string> study_reference_preset(const nlohmann::json& study);

}  // namespace dilatancy::service
