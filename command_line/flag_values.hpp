#pragma once
// Checks and conversions of flag values, shared by the programs' command lines
// (command_line.hpp). Numbers are read whole and strictly (no "nan", "inf", hex, spaces or
// trailing text; the double nearest the decimal text, as std::from_chars gives it), and a value
// out of its range is refused with the range, never clamped.
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace dilatancy::command_line {

// The whole text as a finite double, or nothing ("nan", "inf", "1e5x", "", " 1" and overflow fail).
std::optional<double> parse_finite_number(std::string_view text);

// Allowed values of a number flag: [min, max], or (min, max] when min_exclusive; `integer`:
// whole numbers only. `what` names them in messages ("a number of seconds"); by default
// "an integer" or "a number".
struct NumberRange {
  double min = 0, max = 0;
  bool min_exclusive = false;
  bool integer = false;
  const char* what = nullptr;
};

// "(0, 86400]", "[1, 1e12]": integers below 1e7 in full, other bounds in their shortest form.
std::string format_range(const NumberRange& range);
std::string format_number(double value);

// A CLI11 check: the whole text is a number in `range`; otherwise the message is
// "must be WHAT in RANGE, got 'TEXT'" (CLI11 puts the flag's name before it).
CLI::Validator number_in(const NumberRange& range);

// Declares a number flag: checked by number_in, converted as parse_finite_number does, stored
// in `target`. The target's value when declared is the default the help shows, and the range
// is added to the description. For int targets the range must lie within int.
CLI::Option* add_number(CLI::App& app, const std::string& names, double& target, const NumberRange& range,
                        const std::string& description);
CLI::Option* add_number(CLI::App& app, const std::string& names, int& target, const NumberRange& range,
                        const std::string& description);
CLI::Option* add_number(CLI::App& app, const std::string& names, long long& target, const NumberRange& range,
                        const std::string& description);

// A CLI11 check of a path: not empty, and not a flag ("--output --quiet" is a forgotten file
// name far more often than a file called --quiet): "needs a file name, got '--quiet'".
// `what` names the path in the message ("a directory").
CLI::Validator file_name(const char* what = "a file name");

// A CLI11 check that the value is not empty: "must not be empty".
CLI::Validator not_empty();

}  // namespace dilatancy::command_line
