#pragma once
// The command line of dilatancy-run, read by CLI11 under the house rules (command_line.hpp:
// each flag at most once, '-' and '_' alike in every name). Parameter flags are the ParamSpec
// keys (`--pressure 2e-3`, `--pressure=2e-3`, `--transient-cycles 5` == `--transient_cycles 5`),
// declared from the one table (dilatancy::protocol_param_specs()); each value must be a finite
// number in its key's range. `--preset NAME` replaces the defaults with a named set
// (dilatancy::presets()); parameter flags override it wherever they stand on the line.
#include <optional>
#include <string>
#include <vector>

#include "dilatancy/dump.hpp"
#include "dilatancy/params.hpp"
#include "usage_error.hpp"

namespace dilatancy::cli {

// A malformed command line (unknown flag, missing value, conflicting flags). Exit code 2.
using UsageError = command_line::UsageError;

struct Options {
  ProtocolParams params;  // defaults (or --preset's), overridden by the parameter flags
  std::vector<std::string> params_given;  // the keys of the parameter flags given
  std::optional<std::string> preset, scene, dump, output;
  std::optional<std::string> batch, out;  // --batch FILE --out RESULTS (offline jobs)
  // --dump FILE's format (dump.hpp) and --dump-every K: a frame every K steps (a trajectory)
  // besides the final one; 0: the final frame only.
  DumpFormat dump_format = DumpFormat::json;
  bool dump_format_given = false;
  long long dump_every = 0;
  // Checkpoints of a protocol run (issue 16): --checkpoint FILE written every
  // --checkpoint-every SECONDS (and on SIGINT/SIGTERM), --resume FILE to go on from one.
  std::optional<std::string> checkpoint, resume;
  double checkpoint_every_s = 300;
  bool checkpoint_every_given = false;
  bool quiet = false;
  int threads = 1;  // --threads T: one protocol run's steps on T threads (RunControl::threads)
  // When one is set, nothing else was checked. --help: print help_text.
  bool help = false, version = false, list_presets = false;
  std::string help_text;
};

// Throws UsageError, or InvalidParameter whose field is the flag ("--mu", "--preset") for a
// value that only the whole parameter set rules out. Without --scene the parameters are
// validated together (dilatancy::validate).
Options parse_flags(int argc, const char* const* argv);

}  // namespace dilatancy::cli
