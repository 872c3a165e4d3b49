#include "options.hpp"

#include <charconv>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string_view>

#include "command_line.hpp"
#include "dilatancy/protocol.hpp"
#include "flag_values.hpp"

namespace dilatancy::worker {

namespace {

namespace cl = dilatancy::command_line;

bool is_host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '-' || c == '_';
}

// httplib::Client takes "scheme://host[:port]" and nothing more, so a path is refused here
// rather than silently dropped. Accepted: http:// or https://, a host name, IPv4 address or
// [IPv6] address, an optional port in [1, 65535], an optional trailing slash (dropped).
std::optional<std::string> normalized_server(const std::string& value) {
  std::string_view rest = value;
  if (rest.starts_with("http://")) {
    rest.remove_prefix(7);
  } else if (rest.starts_with("https://")) {
    rest.remove_prefix(8);
  } else {
    return std::nullopt;
  }
  if (rest.ends_with('/')) rest.remove_suffix(1);
  std::size_t host_end = 0;
  if (rest.starts_with('[')) {
    host_end = rest.find(']');
    if (host_end == std::string_view::npos || host_end == 1) return std::nullopt;
    for (char c : rest.substr(1, host_end - 1))
      if (!std::isxdigit(static_cast<unsigned char>(c)) && c != ':' && c != '.') return std::nullopt;
    ++host_end;
  } else {
    while (host_end < rest.size() && is_host_char(rest[host_end])) ++host_end;
    if (host_end == 0) return std::nullopt;
  }
  const std::string_view port = rest.substr(host_end);
  if (!port.empty()) {
    int number = 0;
    const char* end = port.data() + port.size();
    const auto [ptr, ec] = std::from_chars(port.data() + 1, end, number);
    if (port[0] != ':' || port.size() < 2 || ec != std::errc{} || ptr != end || number < 1 || number > 65535)
      return std::nullopt;
  }
  return std::string(value.substr(0, value.size() - (value.ends_with('/') ? 1 : 0)));
}

CLI::Validator server_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (normalized_server(text)) return "";
        return "must be http://HOST:PORT (port in [1, 65535], no path), got '" + text + "'";
      },
      "");
}

CLI::Validator id_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        bool printable = !text.empty() && text.size() <= kMaxIdLength;
        for (unsigned char c : text) printable = printable && c > 0x20 && c < 0x7f;
        if (printable) return "";
        return "must be 1 to " + std::to_string(kMaxIdLength) + " printable ASCII characters without spaces, got '" +
               text + "'";
      },
      "");
}

const char* kDescription =
    "Claims jobs from a dilatancy-server, runs each with the engine, heartbeats its progress and "
    "reports the result or the failure, then claims the next one (server/API.md).";

const char* kUsage =
    "dilatancy-worker --server URL [--token T | --token-file F] [--id NAME]\n"
    "                        [--poll-s 1] [--exit-when-idle] [--max-backoff-s 30]\n"
    "                        [--time-budget-s S] [--checkpoint-every-s 300] [--threads T] [--quiet]";

const char* kFooter =
    "Exit 0 on SIGTERM/SIGINT (a running job is released first) or, with --exit-when-idle, when a "
    "claim finds no job; 1 when the server refuses this worker (wrong token, different engine "
    "version); 2 for a bad command line.";

std::string read_token_file(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  if (!f || !std::getline(f, line)) throw UsageError("--token-file: cannot read a token from '" + path + "'");
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (line.empty()) throw UsageError("--token-file: '" + path + "' holds an empty first line");
  return line;
}

}  // namespace

Options parse_options(int argc, const char* const* argv, const char* env_token,
                      const std::string& default_id) {
  Options opt;
  CLI::App app(kDescription, "dilatancy-worker");
  cl::configure(app, kUsage);
  app.footer(kFooter);
  std::optional<std::string> token, token_file;
  app.add_option_function<std::string>(
         "--server", [&opt](const std::string& url) { opt.server = *normalized_server(url); },
         "the server, http://HOST:PORT")
      ->check(server_check())
      ->type_name("URL")
      ->required();
  app.add_option_function<std::string>(
         "--token", [&token](const std::string& t) { token = t; },
         "sent as 'Authorization: Bearer T'; default $DILATANCY_TOKEN")
      ->check(cl::not_empty())
      ->type_name("T");
  app.add_option_function<std::string>(
         "--token-file", [&token_file](const std::string& path) { token_file = path; },
         "read the token from the first line of F (not on the command line, so not in ps; Slurm "
         "pilots use this)")
      ->check(cl::file_name())
      ->type_name("F");
  cl::add_number(app, "--time-budget-s", opt.time_budget_s,
                 {.min = 0, .max = kMaxTimeBudgetS, .min_exclusive = true, .what = "a number of seconds"},
                 "a pilot's budget from its start: claims only jobs the server estimates to end in what "
                 "is left; exits 0 when too little is left. Under Slurm the claims also carry the Slurm "
                 "job id")
      ->type_name("S")
      ->default_str("");
  cl::add_number(app, "--checkpoint-every-s", opt.checkpoint_every_s,
                 {.min = 0, .max = kMaxSeconds, .what = "a number of seconds"},
                 "upload a checkpoint of the running job every S seconds (the server keeps the latest; "
                 "a requeued job goes on from it), and on SIGTERM before releasing the job; 0: none. "
                 "With --time-budget-s the worker also takes jobs that do not fit in what is left, and "
                 "checkpoints and releases its job shortly before the budget ends")
      ->type_name("S");
  cl::add_number(app, "--threads", opt.threads, {.min = 1, .max = dilatancy::kMaxThreads, .integer = true},
                 "run each job's steps on T threads (a job then takes T cores; results are the same bits "
                 "for the same T, within round-off of other counts)")
      ->type_name("T");
  app.add_option_function<std::string>(
         "--id", [&opt](const std::string& id) { opt.id = id; }, "this worker's id; default <hostname>-<pid>")
      ->check(id_check())
      ->type_name("NAME");
  cl::add_number(app, "--poll-s", opt.poll_s,
                 {.min = 0, .max = kMaxSeconds, .min_exclusive = true, .what = "a number of seconds"},
                 "seconds to wait after a claim finds no job");
  app.add_flag("--exit-when-idle", opt.exit_when_idle, "exit 0 when a claim finds no job instead of waiting");
  cl::add_number(app, "--max-backoff-s", opt.max_backoff_s,
                 {.min = 0, .max = kMaxSeconds, .min_exclusive = true, .what = "a number of seconds"},
                 "longest wait between retries while the server is down or answers 5xx (a ceiling from "
                 "0.5 s doubling up to X; each wait is drawn from the ceiling's upper half, so workers do "
                 "not retry in lockstep)");
  app.add_flag("--quiet", opt.quiet, "log errors only");
  const CLI::Option* version = app.add_flag("--version")->description("engine version, git commit and build type");

  const cl::Parsed parsed = cl::parse(app, argc, argv, {version});
  if (parsed.answered) {
    opt.help = parsed.help;
    opt.help_text = parsed.help_text;
    opt.version = version->count() > 0;
    return opt;
  }
  if (token && token_file) throw UsageError("--token and --token-file: give one of them");
  if (token_file) {
    opt.token = read_token_file(*token_file);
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

}  // namespace dilatancy::worker
