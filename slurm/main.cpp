// dilatancy-slurm: pilot workers under Slurm (README, "Clusters (Slurm) and offline nodes").
//   dilatancy-slurm submit --server URL --pilots K [--concurrent M] --time-limit T
//                          [--partition P] [--account A] [--cpus-per-task C]
//                          [--token-file F] [--dir DIR] [--worker-bin PATH]
//   dilatancy-slurm status ARRAY_JOB_ID
//   dilatancy-slurm cancel ARRAY_JOB_ID
// Output: one JSON document on stdout. Exit 0 done, 2 bad command line (the message names the
// flag), 1 Slurm refused or is unreachable.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "dilatancy/errors.hpp"
#include "launcher.hpp"

namespace {

namespace fs = std::filesystem;
namespace sl = dilatancy::slurm;
using dilatancy::InvalidParameter;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kHelp = R"(usage: dilatancy-slurm submit --server URL --pilots K --time-limit T [--concurrent M]
                              [--partition P] [--account A] [--cpus-per-task C]
                              [--token-file F] [--dir DIR] [--worker-bin PATH]
       dilatancy-slurm status ARRAY_JOB_ID
       dilatancy-slurm cancel ARRAY_JOB_ID

submit: one `sbatch --array=1-K%M` of identical dilatancy-worker pilots pointed at the
server. Each pilot claims jobs until none is left or its time runs low, claiming only jobs
it can finish before its time limit. Prints {"array_job_id", "script", ...}.
  --server URL         the server as the compute nodes reach it (http://HOST:PORT)
  --pilots K           array tasks, in [1, 10000]
  --concurrent M       at most M pilots at once (%M), in [1, K]; default K
  --time-limit T       each pilot's limit: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S (>= 1 minute)
  --partition P, --account A   passed to sbatch
  --cpus-per-task C    in [1, 1024]; default 1 (the engine runs on one core)
  --token-file F       a file holding the server's token, read by each pilot (keep it 0600 on
                       a filesystem the nodes share); default: $DILATANCY_TOKEN is written to
                       DIR/token (0600). The token never appears on a command line.
  --dir DIR            the batch script and the pilots' logs (pilot-ARRAY_TASK.log); default
                       ./dilatancy-pilots
  --worker-bin PATH    dilatancy-worker on the nodes; default: beside this program
status: the array's tasks from scontrol: [{"job_id", "state", "node", "run_time", "reason"}].
cancel: scancel; running pilots get SIGTERM and release their job to the queue.
)";

std::string flag_of(const std::string& field) {
  std::string f = "--" + field;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

int integer_flag(const std::string& flag, const std::string& value) {
  int v = 0;
  const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (value.empty() || ec != std::errc{} || p != value.data() + value.size())
    throw UsageError(flag + ": must be an integer, got '" + value + "'");
  return v;
}

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

void print(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

int submit(int argc, char** argv) {
  std::map<std::string, std::string> v;
  static const char* known[] = {"--server",    "--pilots",        "--concurrent", "--time-limit",
                                "--partition", "--account",       "--cpus-per-task",
                                "--token-file", "--dir",          "--worker-bin"};
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i], value;
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw UsageError(a + ": needs a value");
    }
    bool ok = false;
    for (const char* k : known) ok = ok || a == k;
    if (!ok) throw UsageError("unknown flag " + a + "; see --help");
    if (!v.emplace(a, value).second) throw UsageError(a + ": given more than once");
  }
  for (const char* required : {"--server", "--pilots", "--time-limit"})
    if (!v.count(required)) throw UsageError(std::string(required) + ": required; see --help");
  sl::PilotSpec s;
  s.server = v["--server"];
  s.pilots = integer_flag("--pilots", v["--pilots"]);
  if (v.count("--concurrent")) s.concurrent = integer_flag("--concurrent", v["--concurrent"]);
  s.time_limit = v["--time-limit"];
  if (v.count("--cpus-per-task")) s.cpus_per_task = integer_flag("--cpus-per-task", v["--cpus-per-task"]);
  if (v.count("--partition")) s.partition = v["--partition"];
  if (v.count("--account")) s.account = v["--account"];
  s.dir = absolute(v.count("--dir") ? v["--dir"] : "dilatancy-pilots");
  s.worker_bin = absolute(v.count("--worker-bin") ? v["--worker-bin"] : self_dir() + "/dilatancy-worker");
  if (v.count("--token-file")) s.token_file = absolute(v["--token-file"]);
  sl::validate(s);  // before anything is written
  if (!s.token_file && std::getenv("DILATANCY_TOKEN") && *std::getenv("DILATANCY_TOKEN")) {
    if (::mkdir(s.dir.c_str(), 0700) != 0 && errno != EEXIST)
      throw std::runtime_error("cannot create " + s.dir + ": " + std::strerror(errno));
    const std::string path = s.dir + "/token";
    const mode_t old = ::umask(077);
    {
      std::ofstream f(path, std::ios::trunc);
      f << std::getenv("DILATANCY_TOKEN") << "\n";
      if (!f.flush()) throw std::runtime_error("cannot write " + path);
    }
    ::umask(old);
    ::chmod(path.c_str(), 0600);
    s.token_file = path;
  }
  const sl::Submitted out = sl::submit(s);
  print({{"array_job_id", out.array_job_id},
         {"pilots", s.pilots},
         {"concurrent", s.concurrent.value_or(s.pilots)},
         {"time_limit_s", sl::parse_time_limit(s.time_limit)},
         {"script", out.script_path},
         {"logs", s.dir + "/pilot-" + out.array_job_id + "_*.log"}});
  return 0;
}

int status_or_cancel(const std::string& command, int argc, char** argv) {
  if (argc != 3) throw UsageError(command + ": needs exactly one ARRAY_JOB_ID; see --help");
  const std::string id = argv[2];
  try {
    sl::check_job_id(id);
  } catch (const InvalidParameter& e) {
    throw UsageError(std::string("ARRAY_JOB_ID: must be digits, got '") + id + "'");
  }
  if (command == "cancel") {
    sl::cancel(id);
    print({{"array_job_id", id}, {"cancelled", true}});
    return 0;
  }
  nlohmann::json tasks = nlohmann::json::array();
  std::map<std::string, int> counts;
  for (const sl::PilotState& p : sl::status(id)) {
    tasks.push_back({{"job_id", p.job_id}, {"state", p.state}, {"node", p.node}, {"run_time", p.run_time},
                     {"reason", p.reason}});
    ++counts[p.state];
  }
  print({{"array_job_id", id}, {"tasks", tasks}, {"counts", counts}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (command == "submit") return submit(argc, argv);
    if (command == "status" || command == "cancel") return status_or_cancel(command, argc, argv);
    throw UsageError(command.empty() ? "a command is required: submit, status or cancel; see --help"
                                     : "unknown command '" + command + "'; known: submit, status, cancel");
  } catch (const UsageError& e) {
    std::fprintf(stderr, "dilatancy-slurm: %s\n", e.what());
    return 2;
  } catch (const InvalidParameter& e) {
    const std::string what = e.what();
    std::fprintf(stderr, "dilatancy-slurm: %s%s\n", flag_of(e.field()).c_str(),
                 what.substr(std::min(what.size(), e.field().size())).c_str());
    return 2;
  } catch (const sl::SlurmError& e) {
    std::fprintf(stderr, "dilatancy-slurm: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-slurm: %s\n", e.what());
    return 1;
  }
}
