#include "study_spec.hpp"

#include <algorithm>
#include <set>

#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "api_error.hpp"
#include "object_reader.hpp"
#include "spec_values.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

constexpr long long kMaxStudySeeds = 1000;

std::vector<std::string_view> knob_names() {
  std::vector<std::string_view> names;
  for (const StudyKnob& k : study_knobs()) names.push_back(k.name);
  return names;
}

// "seeds": k or [k1, k2, ...], each a count of seeds 1 … k.
std::vector<long long> seed_counts(const Json& v, const std::string& field) {
  if (v.is_number()) {
    const long long k = integer_at(v, field, 1, kMaxStudySeeds);
    std::vector<long long> out;
    for (long long i = 1; i <= k; ++i) out.push_back(i);
    return out;
  }
  if (!v.is_array() || v.empty())
    throw InvalidParameter(field, "must be a count k (seeds 1 … k) or a non-empty list of counts, got " +
                                      type_name(v));
  std::vector<long long> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(integer_at(v[i], field + "[" + std::to_string(i) + "]", 1, kMaxStudySeeds));
  return out;
}

std::string preset_name_at(const Json& v, const std::string& field) {
  if (!v.is_string()) throw InvalidParameter(field, "must be the name of a preset, got " + type_name(v));
  const std::string name = v.get<std::string>();
  preset_params(name);  // throws naming "preset" and the known ones
  return name;
}

}  // namespace


std::vector<StudyTag> expand_study(const Json& study, const ProtocolParams& base,
                                   const std::vector<StudyReference>& references, const AddStudyJob& add) {
  if (!study.is_object())
    throw InvalidParameter("study", "must be an object {\"knobs\": {...}, \"presets\": [...]}, got " +
                                        type_name(study));
  const json::ObjectReader keys_known(study, "study", {"knobs", "presets", "reference_preset"});
  if (!study.contains("knobs") || !study["knobs"].is_object() || study["knobs"].empty())
    throw InvalidParameter("study.knobs", "is required: an object of at least one knob (" + name_list(knob_names()) +
                                              ") and its values");

  // Read every knob's values first: a bad value is reported before anything is expanded.
  struct Knob {
    std::string name, field;
    std::vector<double> values;
  };
  std::vector<Knob> knobs;
  for (const auto& item : study["knobs"].items()) {
    const std::string field = "study.knobs." + item.key();
    if (!find_study_knob(item.key())) throw InvalidParameter(field, "unknown knob; " + known_names(knob_names()));
    Knob k{item.key(), field, {}};
    if (item.key() == "seeds") {
      for (long long c : seed_counts(item.value(), field)) k.values.push_back(static_cast<double>(c));
    } else {
      k.values = axis_values(item.value(), item.key().c_str(), field);
    }
    // A value given twice would be one point counted twice.
    std::vector<double> sorted = k.values;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      throw InvalidParameter(field, "lists a value more than once");
    knobs.push_back(std::move(k));
  }
  std::vector<std::string> preset_names;
  if (study.contains("presets")) {
    const Json& list = study["presets"];
    if (!list.is_array()) throw InvalidParameter("study.presets", "must be a list of preset names, got " + type_name(list));
    std::set<std::string> seen;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string field = "study.presets[" + std::to_string(i) + "]";
      std::string name = preset_name_at(list[i], field);
      if (!seen.insert(name).second) throw InvalidParameter(field, "lists preset \"" + name + "\" twice");
      preset_names.push_back(std::move(name));
    }
  }
  if (study.contains("reference_preset")) {
    const std::string name = preset_name_at(study["reference_preset"], "study.reference_preset");
    if (std::find(preset_names.begin(), preset_names.end(), name) == preset_names.end())
      throw InvalidParameter("study.reference_preset", "must be one of study.presets, got \"" + name + "\"");
  }

  std::vector<StudyTag> tags;
  const auto at_reference = [](ProtocolParams p, const StudyReference& r) {
    p.pressure = r.pressure;
    p.gamma = r.gamma;
    p.mu = r.mu;
    return p;
  };
  for (std::size_t ref = 0; ref < references.size(); ++ref) {
    const ProtocolParams here = at_reference(base, references[ref]);
    const int r = static_cast<int>(ref);
    for (const Knob& k : knobs)
      for (std::size_t i = 0; i < k.values.size(); ++i) {
        const std::string field = k.field + "[" + std::to_string(i) + "]";
        if (k.name == "seeds") {
          for (long long s = 1; s <= static_cast<long long>(k.values[i]); ++s) {
            ProtocolParams p = here;
            p.seed = s;
            tags.push_back({add(p, field), r, k.name, k.values[i], ""});
          }
        } else {
          ProtocolParams p = here;
          set_param(p, k.name, k.values[i]);
          tags.push_back({add(p, field), r, k.name, k.values[i], ""});
        }
        if (tags.size() > kMaxJobsPerSweep)
          throw ApiError(400, "the study expands to more than " + std::to_string(kMaxJobsPerSweep) +
                                  " points; split it into several studies");
      }
    for (std::size_t i = 0; i < preset_names.size(); ++i) {
      ProtocolParams p = at_reference(preset_params(preset_names[i]), references[ref]);
      p.seed = base.seed;
      tags.push_back({add(p, "study.presets[" + std::to_string(i) + "]"), r, "preset", std::nullopt,
                      preset_names[i]});
    }
  }
  return tags;
}

}  // namespace dilatancy::service
