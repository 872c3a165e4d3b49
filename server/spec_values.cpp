#include "spec_values.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {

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

void check_param(const char* key, double v, const std::string& field) {
  ProtocolParams scratch;
  try {
    set_param(scratch, key, v);
  } catch (const InvalidParameter& e) {
    const std::string what = e.what();
    throw InvalidParameter(field, what.substr(what.find(": ") + 2));
  }
}

double param_at(const char* key, const Json& v, const std::string& field) {
  const ParamSpec* spec = find_param(key);
  double x = 0;
  if (spec && !spec->choices.empty() && v.is_string()) {
    try {
      x = choice_value(*spec, v.get<std::string>());
    } catch (const InvalidParameter& e) {
      const std::string what = e.what();
      throw InvalidParameter(field, what.substr(what.find(": ") + 2));
    }
  } else {
    x = number_at(v, field);
  }
  check_param(key, x, field);
  return x;
}

double short_decimal(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  return std::strtod(text, nullptr);
}

// An axis: a list of values, {"log": [a, b, n]} or {"linear": [a, b, n]}.
std::vector<double> axis_values(const Json& v, const char* key, const std::string& name) {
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
    // 12 significant digits: the short decimal a person would type (1e-4, not
    // 0.00010000000000000003), so a later list naming it finds the same job identity.
    double x = short_decimal(log ? a * std::pow(b / a, t) : a + (b - a) * t);
    if (k == 0) x = a;  // the ends exactly as given
    if (k == n - 1) x = b;
    out.push_back(x);
  }
  return out;
}

std::string number_text(double v, int significant) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

}  // namespace dilatancy::service
