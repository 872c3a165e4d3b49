#pragma once
// Reading the values of a request strictly, shared by the sweep and study parsers: each reader
// names the request's field in its InvalidParameter.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dilatancy::service {

std::string type_name(const nlohmann::json& v);
double number_at(const nlohmann::json& v, const std::string& field);
long long integer_at(const nlohmann::json& v, const std::string& field, long long lo, long long hi);

// v as %g with `significant` digits: the numbers in error messages and reasons ("1e+06", "0.0316").
std::string number_text(double v, int significant = 6);

// A parameter value checked against the engine's range for `key`, the error naming `field`.
void check_param(const char* key, double v, const std::string& field);
// An engine parameter's value at `field`: a number, or a choice's name where the parameter
// names one of a list (normal_law: "hertz_material" → 1); checked as check_param does.
double param_at(const char* key, const nlohmann::json& v, const std::string& field);

// An axis of parameter `key`: a list of values, {"log": [a, b, n]} or {"linear": [a, b, n]};
// `field` names it in errors ("gamma", "study.knobs.dt").
// x rounded to 12 significant digits (the generated points of an axis).
double short_decimal(double x);
std::vector<double> axis_values(const nlohmann::json& v, const char* key, const std::string& field);

}  // namespace dilatancy::service
