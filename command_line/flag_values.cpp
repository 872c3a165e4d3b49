#include "flag_values.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace dilatancy::command_line {

namespace {

bool in_range(const NumberRange& range, double v) {
  const bool above_min = range.min_exclusive ? v > range.min : v >= range.min;
  return above_min && v <= range.max && (!range.integer || v == std::floor(v));
}

std::string what_of(const NumberRange& range) {
  if (range.what) return range.what;
  return range.integer ? "an integer" : "a number";
}

template <class Number>
CLI::Option* add_number_option(CLI::App& app, const std::string& names, Number& target, const NumberRange& range,
                               const std::string& description) {
  CLI::Option* opt = app.add_option_function<std::string>(
      names, [&target](const std::string& text) { target = static_cast<Number>(*parse_finite_number(text)); },
      description + (description.empty() ? "" : "; ") + "in " + format_range(range));
  opt->check(number_in(range));
  opt->type_name(range.integer ? "N" : "X");
  opt->default_str(format_number(static_cast<double>(target)));
  return opt;
}

}  // namespace

std::optional<double> parse_finite_number(std::string_view text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string format_number(double value) {
  char buf[40];
  if (value == std::floor(value) && std::fabs(value) < 1e7) {
    std::snprintf(buf, sizeof buf, "%.0f", value);
    return buf;
  }
  // The shortest %g that reads back as the value, its exponent without '+' and leading zeros.
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  std::string text = buf;
  const auto e = text.find('e');
  if (e == std::string::npos) return text;
  std::string exponent = text.substr(e + 1);
  const bool negative = exponent[0] == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  return text.substr(0, e + 1) + (negative ? "-" : "") + (exponent.empty() ? "0" : exponent);
}

std::string format_range(const NumberRange& range) {
  return std::string(range.min_exclusive ? "(" : "[") + format_number(range.min) + ", " + format_number(range.max) + "]";
}

CLI::Validator number_in(const NumberRange& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        const auto v = parse_finite_number(text);
        if (v && in_range(range, *v)) return "";
        return "must be " + what_of(range) + " in " + format_range(range) + ", got '" + text + "'";
      },
      "");
}

CLI::Option* add_number(CLI::App& app, const std::string& names, double& target, const NumberRange& range,
                        const std::string& description) {
  return add_number_option(app, names, target, range, description);
}

CLI::Option* add_number(CLI::App& app, const std::string& names, int& target, const NumberRange& range,
                        const std::string& description) {
  return add_number_option(app, names, target, range, description);
}

CLI::Option* add_number(CLI::App& app, const std::string& names, long long& target, const NumberRange& range,
                        const std::string& description) {
  return add_number_option(app, names, target, range, description);
}

CLI::Validator file_name(const char* what) {
  return CLI::Validator(
      [what = std::string(what)](std::string& text) -> std::string {
        if (!text.empty() && text.rfind("--", 0) != 0) return "";
        return "needs " + what + ", got '" + text + "'";
      },
      "");
}

CLI::Validator not_empty() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "must not be empty" : ""; }, "");
}

}  // namespace dilatancy::command_line
