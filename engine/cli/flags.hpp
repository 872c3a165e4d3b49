#pragma once
// The command line of dilatancy-run. Parameter flags are the ParamSpec keys (`--pressure 2e-3`,
// `--pressure=2e-3`, `--transient-cycles 5` == `--transient_cycles 5`), parsed strictly: the
// whole value must be a finite number, and each flag may appear once.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dilatancy/params.hpp"

namespace dilatancy::cli {

// A malformed command line (unknown flag, missing value, conflicting flags). Exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  ProtocolParams params;                  // defaults, overridden by the parameter flags
  std::vector<std::string> params_given;  // the keys of the parameter flags given
  std::optional<std::string> scene, dump, output;
  bool quiet = false;
  bool help = false, version = false;  // when set, nothing else was checked
};

// Throws UsageError, or InvalidParameter whose field is the flag ("--mu") for a bad value.
// Without --scene the parameters are validated together (dilatancy::validate).
Options parse_flags(int argc, const char* const* argv);

// The whole text as a finite double, or nothing ("nan", "inf", "1e5x", "" and overflow fail).
std::optional<double> parse_finite_number(std::string_view text);

std::string help_text();

}  // namespace dilatancy::cli
