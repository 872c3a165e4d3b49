#include "options.hpp"

#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <cstdio>
#include <optional>
#include <set>
#include <string_view>

namespace dilatancy::worker {

namespace {

std::optional<double> parse_finite(std::string_view text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string format_number(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

double parse_seconds(const std::string& flag, const std::string& value) {
  const auto v = parse_finite(value);
  if (!v || *v <= 0 || *v > kMaxSeconds)
    throw UsageError(flag + ": must be a number of seconds in (0, " + format_number(kMaxSeconds) +
                     "], got '" + value + "'");
  return *v;
}

bool is_host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '-' || c == '_';
}

// httplib::Client takes "scheme://host[:port]" and nothing more, so a path is refused here
// rather than silently dropped. Accepted: http:// or https://, a host name, IPv4 address or
// [IPv6] address, an optional port in [1, 65535], an optional trailing slash.
std::string parse_server(const std::string& value) {
  const auto bad = [&] {
    return UsageError("--server: must be http://HOST:PORT (port in [1, 65535], no path), got '" + value + "'");
  };
  std::string_view rest = value;
  if (rest.starts_with("http://")) {
    rest.remove_prefix(7);
  } else if (rest.starts_with("https://")) {
    rest.remove_prefix(8);
  } else {
    throw bad();
  }
  if (rest.ends_with('/')) rest.remove_suffix(1);
  std::size_t host_end = 0;
  if (rest.starts_with('[')) {
    host_end = rest.find(']');
    if (host_end == std::string_view::npos || host_end == 1) throw bad();
    for (char c : rest.substr(1, host_end - 1))
      if (!std::isxdigit(static_cast<unsigned char>(c)) && c != ':' && c != '.') throw bad();
    ++host_end;
  } else {
    while (host_end < rest.size() && is_host_char(rest[host_end])) ++host_end;
    if (host_end == 0) throw bad();
  }
  const std::string_view port = rest.substr(host_end);
  if (!port.empty()) {
    int number = 0;
    const char* end = port.data() + port.size();
    const auto [ptr, ec] = std::from_chars(port.data() + 1, end, number);
    if (port[0] != ':' || port.size() < 2 || ec != std::errc{} || ptr != end || number < 1 || number > 65535)
      throw bad();
  }
  return std::string(value.substr(0, value.size() - (value.ends_with('/') ? 1 : 0)));
}

std::string parse_id(const std::string& value) {
  bool printable = !value.empty() && value.size() <= kMaxIdLength;
  for (unsigned char c : value) printable = printable && c > 0x20 && c < 0x7f;
  if (!printable)
    throw UsageError("--id: must be 1 to " + std::to_string(kMaxIdLength) +
                     " printable ASCII characters without spaces, got '" + value + "'");
  return value;
}

}  // namespace

Options parse_options(int argc, const char* const* argv, const char* env_token,
                      const std::string& default_id) {
  Options opt;
  // --help and --version answer whatever else is on the line.
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") opt.help = true;
    if (a == "--version") opt.version = true;
  }
  if (opt.help || opt.version) return opt;

  static const std::set<std::string> toggles{"--exit-when-idle", "--quiet"};
  static const std::set<std::string> valued{"--server",        "--token",         "--id",        "--poll-s",
                                            "--max-backoff-s", "--time-budget-s", "--token-file",
                                            "--checkpoint-every-s"};
  std::set<std::string> seen;
  std::optional<std::string> token, token_file;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0)
      throw UsageError("unexpected argument '" + arg + "'; see --help");
    const auto eq = arg.find('=');
    const std::string flag = arg.substr(0, eq);
    const bool known_toggle = toggles.count(flag) > 0;
    if (!known_toggle && !valued.count(flag)) throw UsageError("unknown flag " + flag + "; see --help");
    if (!seen.insert(flag).second) throw UsageError(flag + ": given more than once");

    if (known_toggle) {
      if (eq != std::string::npos) throw UsageError(flag + ": takes no value");
      (flag == "--quiet" ? opt.quiet : opt.exit_when_idle) = true;
      continue;
    }
    std::string value;
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw UsageError(flag + ": needs a value");
    }

    if (flag == "--server") {
      opt.server = parse_server(value);
    } else if (flag == "--token") {
      if (value.empty()) throw UsageError("--token: must not be empty");
      token = value;
    } else if (flag == "--id") {
      opt.id = parse_id(value);
    } else if (flag == "--token-file") {
      token_file = value;
    } else if (flag == "--time-budget-s") {
      const auto v = parse_finite(value);
      if (!v || *v <= 0 || *v > kMaxTimeBudgetS)
        throw UsageError("--time-budget-s: must be a number of seconds in (0, " + format_number(kMaxTimeBudgetS) +
                         "], got '" + value + "'");
      opt.time_budget_s = *v;
    } else if (flag == "--checkpoint-every-s") {
      const auto v = parse_finite(value);
      if (!v || *v < 0 || *v > kMaxSeconds)
        throw UsageError("--checkpoint-every-s: must be a number of seconds in [0, " + format_number(kMaxSeconds) +
                         "] (0: no checkpoints), got '" + value + "'");
      opt.checkpoint_every_s = *v;
    } else if (flag == "--poll-s") {
      opt.poll_s = parse_seconds(flag, value);
    } else {
      opt.max_backoff_s = parse_seconds(flag, value);
    }
  }
  if (opt.server.empty()) throw UsageError("--server: required (http://HOST:PORT); see --help");
  if (token && token_file) throw UsageError("--token and --token-file: give one of them");
  if (token_file) {
    std::ifstream f(*token_file);
    std::string line;
    if (!f || !std::getline(f, line))
      throw UsageError("--token-file: cannot read a token from '" + *token_file + "'");
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) throw UsageError("--token-file: '" + *token_file + "' holds an empty first line");
    opt.token = line;
  } else if (token) {
    opt.token = *token;
  } else if (env_token && *env_token) {
    opt.token = env_token;
  }
  if (opt.id.empty()) opt.id = default_id;
  return opt;
}

std::string slurm_job_from_environment() {
  const auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return std::string(v ? v : "");
  };
  const auto digits = [](const std::string& s) {
    if (s.empty() || s.size() > 40) return false;
    for (char c : s)
      if (c < '0' || c > '9') return false;
    return true;
  };
  const std::string array = env("SLURM_ARRAY_JOB_ID"), task = env("SLURM_ARRAY_TASK_ID");
  if (digits(array) && digits(task)) return array + "_" + task;
  const std::string job = env("SLURM_JOB_ID");
  return digits(job) ? job : "";
}

std::string help_text() {
  return "usage: dilatancy-worker --server URL [--token T | --token-file F] [--id NAME]\n"
         "                        [--poll-s 1] [--exit-when-idle] [--max-backoff-s 30]\n"
         "                        [--time-budget-s S] [--checkpoint-every-s 300] [--quiet]\n"
         "\n"
         "Claims jobs from a dilatancy-server, runs each with the engine, heartbeats its\n"
         "progress and reports the result or the failure, then claims the next one\n"
         "(server/API.md). Exit 0 on SIGTERM/SIGINT (a running job is released first) or,\n"
         "with --exit-when-idle, when a claim finds no job; 1 when the server refuses this\n"
         "worker (wrong token, different engine version); 2 for a bad command line.\n"
         "\n"
         "  --server URL        the server, http://HOST:PORT (required)\n"
         "  --token T           sent as 'Authorization: Bearer T'; default $DILATANCY_TOKEN\n"
         "  --token-file F      read the token from the first line of F (not on the command\n"
         "                      line, so not in ps; Slurm pilots use this)\n"
         "  --time-budget-s S   a pilot's budget from its start: claims only jobs the server\n"
         "                      estimates to end in what is left; exits 0 when too little is\n"
         "                      left. Under Slurm the claims also carry the Slurm job id.\n"
         "  --checkpoint-every-s S\n"
         "                      upload a checkpoint of the running job every S seconds (the\n"
         "                      server keeps the latest; a requeued job goes on from it), and\n"
         "                      on SIGTERM before releasing the job; default 300, 0: none.\n"
         "                      With --time-budget-s the worker also takes jobs that do not\n"
         "                      fit in what is left, and checkpoints and releases its job\n"
         "                      shortly before the budget ends\n"
         "  --id NAME           this worker's id; default <hostname>-<pid>\n"
         "  --poll-s X          seconds to wait after a claim finds no job; default 1,\n"
         "                      in (0, 86400]\n"
         "  --exit-when-idle    exit 0 when a claim finds no job instead of waiting\n"
         "  --max-backoff-s X   longest wait between retries while the server is down or\n"
         "                      answers 5xx (a ceiling from 0.5 s doubling up to X; each\n"
         "                      wait is drawn from the ceiling's upper half, so workers\n"
         "                      do not retry in lockstep); default 30, in (0, 86400]\n"
         "  --quiet             log errors only\n"
         "  --help, --version\n";
}

}  // namespace dilatancy::worker
