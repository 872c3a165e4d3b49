#include "study_knobs.hpp"

namespace dilatancy::service {

using Json = nlohmann::json;

const std::vector<StudyKnob>& study_knobs() {
  static const std::vector<StudyKnob> knobs{{"dt", true},
                                            {"frequency", true},
                                            {"n", false},
                                            {"transient_cycles", false},
                                            {"measured_cycles", false},
                                            {"seeds", false}};
  return knobs;
}

const StudyKnob* find_study_knob(std::string_view name) {
  for (const StudyKnob& k : study_knobs())
    if (name == k.name) return &k;
  return nullptr;
}

std::optional<std::string> study_reference_preset(const Json& study) {
  if (study.contains("reference_preset")) return study["reference_preset"].get<std::string>();
  if (!study.contains("presets") || study["presets"].empty()) return std::nullopt;
  for (const Json& p : study["presets"])
    if (p == "paper") return std::string("paper");
  return study["presets"].back().get<std::string>();
}

}  // namespace dilatancy::service
