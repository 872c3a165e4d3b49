#include "sweep_spec.hpp"

#include <cmath>
#include <set>

#include "api_error.hpp"
#include "dilatancy/cost_model.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/version.hpp"
#include "engine_json.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

std::string type_name(const Json& v) {
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

double number_at(const Json& v, const std::string& field) {
  if (!v.is_number()) throw InvalidParameter(field, "must be a number, got " + type_name(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InvalidParameter(field, "must be a finite number");
  return x;
}

long long integer_at(const Json& v, const std::string& field, long long lo, long long hi) {
  const double x = number_at(v, field);
  if (x != std::floor(x) || x < static_cast<double>(lo) || x > static_cast<double>(hi))
    throw InvalidParameter(field, "must be an integer in [" + std::to_string(lo) + ", " +
                                      std::to_string(hi) + "], got " + v.dump());
  return static_cast<long long>(x);
}

// A parameter value checked against the engine's range, the error naming `field`.
void check_param(const char* key, double v, const std::string& field) {
  ProtocolParams scratch;
  try {
    set_param(scratch, key, v);
  } catch (const InvalidParameter& e) {
    const std::string what = e.what();
    throw InvalidParameter(field, what.substr(what.find(": ") + 2));
  }
}

// An axis: a list of values, {"log": [a, b, n]} or {"linear": [a, b, n]}.
std::vector<double> axis_values(const Json& v, const char* key) {
  const std::string name = key;
  std::vector<double> out;
  if (v.is_array()) {
    if (v.empty()) throw InvalidParameter(name, "must list at least one value");
    if (v.size() > static_cast<std::size_t>(kMaxAxisPoints))
      throw InvalidParameter(name, "lists more than " + std::to_string(kMaxAxisPoints) + " values");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string field = name + "[" + std::to_string(i) + "]";
      const double x = number_at(v[i], field);
      check_param(key, x, field);
      out.push_back(x);
    }
    return out;
  }
  if (!v.is_object() || v.size() != 1 || !(v.contains("log") || v.contains("linear")))
    throw InvalidParameter(name, "must be a list of numbers or {\"log\": [from, to, n]} or "
                                 "{\"linear\": [from, to, n]}, got " + type_name(v));
  const bool log = v.contains("log");
  const std::string field = name + (log ? ".log" : ".linear");
  const Json& r = log ? v["log"] : v["linear"];
  if (!r.is_array() || r.size() != 3)
    throw InvalidParameter(field, "must be [from, to, n], got " + r.dump());
  const double a = number_at(r[0], field + "[0]"), b = number_at(r[1], field + "[1]");
  const long long n = integer_at(r[2], field + "[2]", 1, kMaxAxisPoints);
  if (log && !(a > 0 && b > 0))
    throw InvalidParameter(field, "a logarithmic range needs from > 0 and to > 0, got " + r.dump());
  check_param(key, a, field + "[0]");
  check_param(key, b, field + "[1]");
  for (long long k = 0; k < n; ++k) {
    const double t = n == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(n - 1);
    double x = log ? a * std::pow(b / a, t) : a + (b - a) * t;
    if (k == 0) x = a;  // the ends exactly as given, whatever the rounding in between
    if (k == n - 1) x = b;
    out.push_back(x);
  }
  return out;
}

std::vector<long long> seed_values(const Json& v) {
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

std::string canonical_params(const ProtocolParams& p) { return json::to_json(p).dump(); }

double estimated_seconds(const ProtocolParams& p) { return estimate_cost(p).seconds; }

std::string job_identity(const ProtocolParams& p) {
  return "engine " + build_info().version + " " + canonical_params(p);
}

SweepSpec parse_sweep(const Json& body) {
  if (!body.is_object()) throw InvalidParameter("body", "must be a JSON object, got " + type_name(body));
  static const std::set<std::string> known{"name",  "pressure", "gamma",  "mu",
                                           "seeds", "preset",   "params", "priority"};
  for (const auto& item : body.items())
    if (!known.count(item.key()))
      throw unknown_key("", item.key(), "name, pressure, gamma, mu, seeds, preset, params, priority");
  SweepSpec spec;
  if (!body.contains("name")) throw InvalidParameter("name", "is required: a string of 1 to 200 characters");
  if (!body["name"].is_string())
    throw InvalidParameter("name", "must be a string of 1 to 200 characters, got " + type_name(body["name"]));
  spec.name = body["name"].get<std::string>();
  if (spec.name.empty() || spec.name.size() > 200)
    throw InvalidParameter("name", "must be a string of 1 to 200 characters, got " +
                                       std::to_string(spec.name.size()));
  if (body.contains("priority"))
    spec.priority = static_cast<int>(integer_at(body["priority"], "priority", -kMaxPriority, kMaxPriority));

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
    for (const auto& item : params.items()) {
      const std::string field = "params." + item.key();
      if (item.key() == "pressure" || item.key() == "gamma" || item.key() == "mu" || item.key() == "seed")
        throw InvalidParameter(field, "is swept: give it as the sweep's \"" +
                                          std::string(item.key() == "seed" ? "seeds" : item.key()) +
                                          "\" instead");
      if (!find_param(item.key())) {
        std::string list;
        for (const ParamSpec& s : protocol_param_specs())
          if (std::string(s.key) != "pressure" && std::string(s.key) != "gamma" &&
              std::string(s.key) != "mu" && std::string(s.key) != "seed")
            list += (list.empty() ? "" : ", ") + std::string(s.key);
        throw unknown_key("params", item.key(), list);
      }
      const double v = number_at(item.value(), field);
      check_param(item.key().c_str(), v, field);
      set_param(base, item.key(), v);
    }
  }

  const auto axis = [&](const char* key, double fallback) {
    return body.contains(key) ? axis_values(body[key], key) : std::vector<double>{fallback};
  };
  const std::vector<double> pressures = axis("pressure", base.pressure);
  const std::vector<double> gammas = axis("gamma", base.gamma);
  const std::vector<double> mus = axis("mu", base.mu);
  const std::vector<long long> seeds =
      body.contains("seeds") ? seed_values(body["seeds"]) : std::vector<long long>{1};

  const double count = static_cast<double>(pressures.size()) * gammas.size() * mus.size() * seeds.size();
  if (count > static_cast<double>(kMaxJobsPerSweep))
    throw ApiError(400, "the sweep expands to " + std::to_string(static_cast<long long>(count)) +
                                   " jobs, more than the cap of " + std::to_string(kMaxJobsPerSweep) +
                                   " jobs per sweep; split it into several sweeps");

  std::set<std::string> seen;
  for (double pressure : pressures)
    for (double mu : mus)
      for (double gamma : gammas)
        for (long long seed : seeds) {
          ProtocolParams p = base;
          p.pressure = pressure;
          p.gamma = gamma;
          p.mu = mu;
          p.seed = seed;
          try {
            validate(p);
          } catch (const InvalidParameter& e) {
            // Constraints between fields (dt against μ's stability limit, samples per cycle):
            // name the request's field that holds the value.
            const std::string f = e.field();
            const bool axis_key = f == "pressure" || f == "gamma" || f == "mu";
            const std::string what = e.what();
            throw InvalidParameter(axis_key ? f : (f == "seed" ? "seeds" : "params." + f),
                                   what.substr(what.find(": ") + 2));
          }
          std::string identity = job_identity(p);
          if (!seen.insert(identity).second) continue;
          spec.jobs.push_back(
              {std::move(identity), canonical_params(p), pressure, gamma, mu, seed, estimated_seconds(p)});
        }
  return spec;
}

}  // namespace dilatancy::service
