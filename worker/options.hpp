#pragma once
// The command line of dilatancy-worker (server/API.md, "Processes"), read by CLI11 under the
// house rules (command_line.hpp): an unknown flag, a missing or malformed value, or a flag given
// twice is a UsageError (exit 2) whose message names the flag and what it accepts.
#include <cstddef>
#include <string>

#include "dilatancy/test_hooks.hpp"
#include "usage_error.hpp"

namespace dilatancy::worker {

using UsageError = command_line::UsageError;

struct Options {
  std::string server;  // "http://HOST:PORT", without a trailing slash
  std::string token;   // empty: send no Authorization header
  std::string id;      // the worker id the server sees; default "<hostname>-<pid>"
  double poll_s = 1;   // wait after a claim that found no job
  bool exit_when_idle = false;
  double max_backoff_s = 30;  // ceiling of the exponential backoff after network/5xx errors
  bool quiet = false;
  // A pilot's time budget (seconds from start): each claim says what is left, so the server
  // hands out only a job that fits; the worker exits 0 when too little is left. 0: none.
  double time_budget_s = 0;
  // Checkpoints (issue 16): uploaded every this many seconds while a job runs, so that a
  // requeued job goes on from the latest; 0: none. With a time budget the worker also takes
  // jobs that do not fit, and checkpoints and releases its job before its time ends.
  double checkpoint_every_s = 300;
  // Threads for each job's steps (RunControl::threads): a job then takes T cores' worth, so a
  // machine runs cores/T such workers (dilatancy-server --worker-threads).
  int threads = 1;
  std::string slurm_job;  // from the Slurm environment ("12345_7"); empty outside Slurm
  dilatancy::TestHooks test_hooks;  // tests only: DILATANCY_TEST_* (dilatancy/test_hooks.hpp)
  // When one is set, nothing else was checked. --help: print help_text.
  bool help = false, version = false;
  std::string help_text;
};

inline constexpr double kMaxTimeBudgetS = 366 * 86400.0;

inline constexpr double kMaxSeconds = 86400;  // upper bound of --poll-s and --max-backoff-s
inline constexpr std::size_t kMaxIdLength = 200;

// `env_token` is DILATANCY_TOKEN (nullptr when unset), the fallback of --token; --token and
// --token-file (the file's first line) win over it, and given both, that is an error. (Not
// CLI11's own environment fallback: it counts the variable as --token given, and a Slurm pilot,
// started with --token-file, inherits DILATANCY_TOKEN from its submitter's shell.)
// `default_id` is used when --id is absent.
Options parse_options(int argc, const char* const* argv, const char* env_token,
                      const std::string& default_id);

// SLURM_ARRAY_JOB_ID_SLURM_ARRAY_TASK_ID for an array task, else SLURM_JOB_ID, else "".
std::string slurm_job_from_environment();

}  // namespace dilatancy::worker
