#include "sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <cctype>
#include <cstring>

#include "api_error.hpp"
#include "dilatancy/cost_model.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"
#include "grid_axes.hpp"
#include "object_reader.hpp"
#include "spec_values.hpp"
#include "study_spec.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

// The parameters a sweep gives as its axes and seeds, never in "params".

std::vector<long long> seed_list(const Json& v) {
  const ParamSpec* spec = find_param("seed");
  const auto max_seed = static_cast<long long>(spec->max);
  std::vector<long long> out;
  if (v.is_array()) {
    if (v.empty()) throw InvalidParameter("seeds", "must list at least one seed");
    if (v.size() > static_cast<std::size_t>(kMaxAxisPoints))
      throw InvalidParameter("seeds", "lists more than " + std::to_string(kMaxAxisPoints) + " seeds");
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(integer_at(v[i], "seeds[" + std::to_string(i) + "]", 0, max_seed));
    return out;
  }
  if (!v.is_number())
    throw InvalidParameter("seeds", "must be a count (seeds 1..k) or a list of seeds, got " + type_name(v));
  const long long k = integer_at(v, "seeds", 1, kMaxAxisPoints);
  for (long long s = 1; s <= k; ++s) out.push_back(s);
  return out;
}

}  // namespace

std::vector<long long> seed_values(const Json& body) {
  return body.contains("seeds") ? seed_list(body["seeds"]) : std::vector<long long>{1};
}

std::string canonical_params(const ProtocolParams& p) { return json::to_json(p).dump(); }

double estimated_seconds(const ProtocolParams& p) { return estimate_cost(p).seconds; }

// Parameters added after results were stored under the same engine version: left out of the
// identity while at their default, so those results keep being found and reused (an older
// database, an archive brought back) — they ran with that default.
constexpr const char* kLaterParams[] = {"phi_ini_region", "damping_velocity", "slip_rule",    "pressure_ramp_steps",
                                        "wall_damping",   "normal_law",       "youngs_modulus", "poisson_ratio",
                                        "hertz_damping",  "hertz_x_gamma"};

std::string job_identity(const ProtocolParams& p) {
  Json params = json::to_json(p);
  const Json defaults = json::to_json(ProtocolParams{});
  for (const char* key : kLaterParams)
    if (params[key] == defaults[key]) params.erase(key);
  return "engine " + build_info().version + " " + params.dump();
}

void fill_later_params(Json& params) {
  static const Json defaults = json::to_json(ProtocolParams{});
  if (!params.is_object()) return;
  for (const char* key : kLaterParams)
    if (!params.contains(key)) params[key] = defaults[key];
}

SweepNotes parse_notes(const Json& body) {
  SweepNotes notes;
  if (body.contains("description")) {
    const auto& d = body["description"];
    if (!d.is_string() || d.get_ref<const std::string&>().size() > kMaxDescription)
      throw InvalidParameter("description", "must be a string of at most " + std::to_string(kMaxDescription) +
                                                " characters, got " +
                                                (d.is_string() ? std::to_string(d.get_ref<const std::string&>().size()) +
                                                                     " characters"
                                                               : type_name(d)));
    notes.description = d.get<std::string>();
  }
  if (body.contains("tags")) {
    const auto& t = body["tags"];
    if (!t.is_array() || t.size() > kMaxTags)
      throw InvalidParameter("tags", "must be an array of at most " + std::to_string(kMaxTags) + " tags, got " +
                                         (t.is_array() ? std::to_string(t.size()) + " tags" : type_name(t)));
    std::vector<std::string> tags;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string field = "tags[" + std::to_string(i) + "]";
      const auto& v = t[i];
      const std::string text = v.is_string() ? v.get<std::string>() : std::string();
      bool ok = v.is_string() && !text.empty() && text.size() <= 64 && std::isalnum(static_cast<unsigned char>(text[0]));
      for (char c : text) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._:+-/", c));
      if (!ok)
        throw InvalidParameter(field,
                               "must be 1 to 64 letters, digits or . _ : + - /, starting with a letter or digit, got " +
                                   v.dump());
      if (std::find(tags.begin(), tags.end(), text) != tags.end())
        throw InvalidParameter(field, "repeats \"" + text + "\"");
      tags.push_back(text);
    }
    notes.tags = std::move(tags);
  }
  return notes;
}

SweepSpec parse_sweep(const Json& body) {
  const json::ObjectReader b(body, "", {"name", "pressure", "gamma", "mu", "seeds", "preset", "params", "priority",
                                        "study", "description", "tags", "goal"});
  if (b.has("study") && b.has("seeds"))
    throw InvalidParameter("seeds", "a study varies the seeds as a knob: give them as study.knobs.seeds");
  SweepSpec spec;
  spec.name = b.text("name", 200);
  spec.priority = static_cast<int>(b.optional_integer("priority", -kMaxPriority, kMaxPriority).value_or(0));
  spec.notes = parse_notes(body);

  std::string preset = "standard";
  if (body.contains("preset")) {
    if (!body["preset"].is_string())
      throw InvalidParameter("preset", "must be the name of a preset, got " + type_name(body["preset"]));
    preset = body["preset"].get<std::string>();
  }
  ProtocolParams base = preset_params(preset);  // InvalidParameter("preset", …) when unknown

  if (body.contains("params")) {
    const Json& params = body["params"];
    if (!params.is_object())
      throw InvalidParameter("params", "must be an object of engine parameters, got " + type_name(params));
    // The first key that is swept or unknown, in the keys' order, is the one refused.
    for (const auto& item : params.items()) {
      if (is_swept(item.key()))
        throw InvalidParameter("params." + item.key(), "is swept: give it as the sweep's \"" +
                                                           std::string(item.key() == "seed" ? "seeds" : item.key()) +
                                                           "\" instead");
      if (!find_param(item.key())) break;
    }
    static const std::vector<std::string> settable = [] {
      std::vector<std::string> keys;
      for (const ParamSpec& s : protocol_param_specs())
        if (!is_swept(s.key)) keys.emplace_back(s.key);
      return keys;
    }();
    const json::ObjectReader p(params, "params", settable);
    for (const auto& item : params.items()) {
      const std::string field = p.field(item.key());
      set_param(base, item.key(), param_at(item.key().c_str(), item.value(), field));
    }
  }

  const auto axis = [&](const char* key, double fallback) {
    return body.contains(key) ? axis_values(body[key], key, key) : std::vector<double>{fallback};
  };
  const std::vector<double> pressures = axis("pressure", base.pressure);
  const std::vector<double> gammas = axis("gamma", base.gamma);
  const std::vector<double> mus = axis("mu", base.mu);
  const std::vector<long long> seeds = seed_values(body);
  if (b.has("goal")) {
    if (b.has("study")) throw InvalidParameter("goal", "a study varies its knobs one at a time: it takes no goal");
    spec.goal = parse_goal(body["goal"]);
    if (spec.goal->delta_phi_error && seeds.size() < 2)
      throw InvalidParameter("seeds", "a goal with delta_phi_error needs a between-seed error: at least 2 seeds, got " +
                                          std::to_string(seeds.size()));
    if (spec.goal->gamma_resolution &&
        std::count_if(gammas.begin(), gammas.end(), [](double g) { return g > 0; }) < 2)
      throw InvalidParameter("gamma", "a goal with gamma_resolution refines between grid points: give at least 2 "
                                      "values of gamma above 0");
  }
  spec.seeds = seeds;

  const double count = static_cast<double>(pressures.size()) * gammas.size() * mus.size() * seeds.size();
  if (count > static_cast<double>(kMaxJobsPerSweep))
    throw ApiError(400, "the sweep expands to " + std::to_string(static_cast<long long>(count)) +
                                   " jobs, more than the cap of " + std::to_string(kMaxJobsPerSweep) +
                                   " jobs per sweep; split it into several sweeps");

  std::map<std::string, std::size_t> index_of;  // identity → index in spec.jobs
  // Validates p, names the request's field that holds a bad value, and adds the job once.
  const auto add = [&](const ProtocolParams& p, const std::string& value_field) -> std::size_t {
    try {
      validate(p);
    } catch (const InvalidParameter& e) {
      // Constraints between fields (dt against μ's stability limit, samples per cycle):
      // name the request's field that holds the value.
      const std::string f = e.field();
      const bool axis_key = f == "pressure" || f == "gamma" || f == "mu";
      const std::string what = e.what();
      const std::string named = !value_field.empty() ? value_field
                                : axis_key           ? f
                                : f == "seed"        ? std::string("seeds")
                                                     : "params." + f;
      throw InvalidParameter(named, what.substr(what.find(": ") + 2));
    }
    std::string identity = job_identity(p);
    const auto [it, added] = index_of.try_emplace(identity, spec.jobs.size());
    if (!added) return it->second;
    const CostEstimate cost = estimate_cost(p);
    spec.estimated_seconds += cost.seconds;
    spec.estimate_measured = spec.estimate_measured && cost.measured;
    spec.jobs.push_back({std::move(identity), canonical_params(p), p.pressure, p.gamma, p.mu, p.seed, cost.seconds});
    return it->second;
  };

  if (body.contains("study")) {
    // A study's reference points are the product of the axes; its knobs vary one at a time.
    std::vector<StudyReference> references;
    for (double pressure : pressures)
      for (double mu : mus)
        for (double gamma : gammas) references.push_back({pressure, gamma, mu});
    spec.study = expand_study(body["study"], base, references, add);
    // Workers claim in insertion order: the longest jobs first (LPT) keep the last minutes
    // from being one long job on one worker while the others idle.
    std::vector<std::size_t> order(spec.jobs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return spec.jobs[a].estimated_s > spec.jobs[b].estimated_s;
    });
    std::vector<std::size_t> new_index(order.size());
    std::vector<NewJob> sorted;
    sorted.reserve(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      new_index[order[i]] = i;
      sorted.push_back(std::move(spec.jobs[order[i]]));
    }
    spec.jobs = std::move(sorted);
    for (StudyTag& t : spec.study) t.job = new_index[t.job];
    return spec;
  }

  for (double pressure : pressures)
    for (double mu : mus)
      for (double gamma : gammas)
        for (long long seed : seeds) {
          ProtocolParams p = base;
          p.pressure = pressure;
          p.gamma = gamma;
          p.mu = mu;
          p.seed = seed;
          add(p, "");
        }
  return spec;
}

}  // namespace dilatancy::service
