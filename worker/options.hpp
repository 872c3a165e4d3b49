#pragma once
// The command line of dilatancy-worker (server/API.md, "Processes"). Parsed strictly: an
// unknown flag, a missing or malformed value, or a flag given twice is a UsageError (exit 2)
// whose message names the flag and what it accepts.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace dilatancy::worker {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string server;  // "http://HOST:PORT", without a trailing slash
  std::string token;   // empty: send no Authorization header
  std::string id;      // the worker id the server sees; default "<hostname>-<pid>"
  double poll_s = 1;   // wait after a claim that found no job
  bool exit_when_idle = false;
  double max_backoff_s = 30;  // ceiling of the exponential backoff after network/5xx errors
  bool quiet = false;
  bool help = false, version = false;  // when set, nothing else was checked
};

inline constexpr double kMaxSeconds = 86400;  // upper bound of --poll-s and --max-backoff-s
inline constexpr std::size_t kMaxIdLength = 200;

// `env_token` is DILATANCY_TOKEN (nullptr when unset); --token wins over it.
// `default_id` is used when --id is absent.
Options parse_options(int argc, const char* const* argv, const char* env_token,
                      const std::string& default_id);

std::string help_text();

}  // namespace dilatancy::worker
