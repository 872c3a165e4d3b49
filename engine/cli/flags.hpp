#pragma once
// The command line of dilatancy-run. Parameter flags are the ParamSpec keys (`--pressure 2e-3`,
// `--pressure=2e-3`, `--transient-cycles 5` == `--transient_cycles 5`), parsed strictly: the
// whole value must be a finite number, and each flag may appear once. `--preset NAME` replaces
// the defaults with a named set (dilatancy::presets()); parameter flags override it wherever
// they stand on the line.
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
  ProtocolParams params;  // defaults (or --preset's), overridden by the parameter flags
  std::vector<std::string> params_given;  // the keys of the parameter flags given
  std::optional<std::string> preset, scene, dump, output;
  std::optional<std::string> batch, out;  // --batch FILE --out RESULTS (offline jobs)
  bool quiet = false;
  bool help = false, version = false, list_presets = false;  // when set, nothing else was checked
};

// Throws UsageError, or InvalidParameter whose field is the flag ("--mu", "--preset") for a bad
// value or an unknown preset. Without --scene the parameters are validated together
// (dilatancy::validate).
Options parse_flags(int argc, const char* const* argv);

// The whole text as a finite double, or nothing ("nan", "inf", "1e5x", "" and overflow fail).
std::optional<double> parse_finite_number(std::string_view text);

std::string help_text();

}  // namespace dilatancy::cli
