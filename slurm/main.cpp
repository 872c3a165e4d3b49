// dilatancy-slurm: pilot workers under Slurm (docs/clusters.md, "Clusters (Slurm) and offline nodes").
//   dilatancy-slurm submit --server URL --pilots K [--concurrent M] --time-limit T
//                          [--partition P] [--account A] [--cpus-per-task C]
//                          [--token-file F] [--dir DIR] [--worker-bin PATH]
//   dilatancy-slurm status ARRAY_JOB_ID
//   dilatancy-slurm cancel ARRAY_JOB_ID
// CLI11 subcommands, each with its own --help (command_line.hpp's rules).
// Output: one JSON document on stdout. Exit 0 done, 2 bad command line (the message names the
// flag), 1 Slurm refused or is unreachable.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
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

#include "command_line.hpp"
#include "dilatancy/errors.hpp"
#include "flag_values.hpp"
#include "launcher.hpp"

namespace {

namespace fs = std::filesystem;
namespace sl = dilatancy::slurm;
using dilatancy::InvalidParameter;

using dilatancy::command_line::UsageError;
namespace cl = dilatancy::command_line;

const char* kDescription =
    "Pilot workers under Slurm (docs/clusters.md, \"Clusters (Slurm) and offline nodes\"). Output: one JSON "
    "document on stdout.";

const char* kUsage =
    "dilatancy-slurm submit --server URL --pilots K --time-limit T [--concurrent M]\n"
    "                              [--partition P] [--account A] [--cpus-per-task C]\n"
    "                              [--token-file F] [--dir DIR] [--worker-bin PATH]\n"
    "       dilatancy-slurm status ARRAY_JOB_ID\n"
    "       dilatancy-slurm cancel ARRAY_JOB_ID";

const char* kFooter =
    "Exit 0 done, 2 bad command line (the message names the flag), 1 Slurm refused or is "
    "unreachable. `dilatancy-slurm COMMAND --help` describes each command's flags.";

std::string flag_of(const std::string& field) {
  std::string f = "--" + field;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

CLI::Validator job_id_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          sl::check_job_id(text);
        } catch (const InvalidParameter&) {
          return "must be digits, got '" + text + "'";
        }
        return "";
      },
      "");
}

// submit's flags as given; submit() fills in the defaults and makes the paths absolute.
struct SubmitFlags {
  sl::PilotSpec spec;
  std::optional<int> concurrent;
  std::optional<std::string> dir, worker_bin;
};

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

void print(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

int submit(SubmitFlags flags) {
  sl::PilotSpec s = std::move(flags.spec);
  s.concurrent = flags.concurrent;
  s.dir = absolute(flags.dir.value_or("dilatancy-pilots"));
  s.worker_bin = absolute(flags.worker_bin.value_or(self_dir() + "/dilatancy-worker"));
  if (s.token_file) s.token_file = absolute(*s.token_file);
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

int status_or_cancel(const std::string& command, const std::string& id) {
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
    CLI::App app(kDescription, "dilatancy-slurm");
    cl::configure(app, kUsage);
    app.footer(kFooter);
    app.require_subcommand(1);

    SubmitFlags flags;
    CLI::App* submit_command = app.add_subcommand(
        "submit",
        "one `sbatch --array=1-K%M` of identical dilatancy-worker pilots pointed at the server. Each "
        "pilot claims jobs until none is left or its time runs low, claiming only jobs it can finish "
        "before its time limit. Prints {\"array_job_id\", \"script\", ...}.");
    cl::set_usage(*submit_command,
                  "dilatancy-slurm submit --server URL --pilots K --time-limit T [--concurrent M]\n"
                  "                              [--partition P] [--account A] [--cpus-per-task C]\n"
                  "                              [--token-file F] [--dir DIR] [--worker-bin PATH]");
    submit_command->footer(
        "Without --token-file, $DILATANCY_TOKEN is written to DIR/token (0600). The token never "
        "appears on a command line.");
    submit_command->add_option("--server", flags.spec.server, "the server as the compute nodes reach it (http://HOST:PORT)")
        ->type_name("URL")
        ->required();
    // The ranges are sl::validate's (shared with POST /api/slurm/pilots), which also checks
    // --concurrent against --pilots.
    cl::add_number(*submit_command, "--pilots", flags.spec.pilots,
                   {.min = 1, .max = sl::kMaxPilots, .integer = true}, "array tasks")
        ->type_name("K")
        ->default_str("")
        ->required();
    int concurrent = 0;
    const CLI::Option* concurrent_flag =
        cl::add_number(*submit_command, "--concurrent", concurrent, {.min = 1, .max = sl::kMaxPilots, .integer = true},
                       "at most M pilots at once (%M), at most K; default K")
            ->type_name("M")
            ->default_str("");
    submit_command
        ->add_option("--time-limit", flags.spec.time_limit,
                     "each pilot's limit: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S (>= 1 minute)")
        ->type_name("T")
        ->required();
    submit_command
        ->add_option_function<std::string>(
            "--partition", [&flags](const std::string& p) { flags.spec.partition = p; }, "passed to sbatch")
        ->type_name("P");
    submit_command
        ->add_option_function<std::string>(
            "--account", [&flags](const std::string& a) { flags.spec.account = a; }, "passed to sbatch")
        ->type_name("A");
    cl::add_number(*submit_command, "--cpus-per-task", flags.spec.cpus_per_task,
                   {.min = 1, .max = sl::kMaxCpusPerTask, .integer = true}, "the engine runs on one core")
        ->type_name("C");
    submit_command
        ->add_option_function<std::string>(
            "--token-file", [&flags](const std::string& f) { flags.spec.token_file = f; },
            "a file holding the server's token, read by each pilot (keep it 0600 on a filesystem the "
            "nodes share); default: $DILATANCY_TOKEN is written to DIR/token (0600)")
        ->check(cl::file_name())
        ->type_name("F");
    submit_command
        ->add_option_function<std::string>(
            "--dir", [&flags](const std::string& d) { flags.dir = d; },
            "the batch script and the pilots' logs (pilot-ARRAY_TASK.log); default ./dilatancy-pilots")
        ->check(cl::file_name("a directory"))
        ->type_name("DIR");
    submit_command
        ->add_option_function<std::string>(
            "--worker-bin", [&flags](const std::string& w) { flags.worker_bin = w; },
            "dilatancy-worker on the nodes; default: beside this program")
        ->check(cl::file_name())
        ->type_name("PATH");

    std::string job_id;
    CLI::App* status_command = app.add_subcommand(
        "status", "the array's tasks from scontrol: [{\"job_id\", \"state\", \"node\", \"run_time\", \"reason\"}]");
    cl::set_usage(*status_command, "dilatancy-slurm status ARRAY_JOB_ID");
    status_command->add_option("ARRAY_JOB_ID", job_id, "the array job's id, as submit printed it")
        ->check(job_id_check())
        ->type_name("")
        ->required();
    CLI::App* cancel_command =
        app.add_subcommand("cancel", "scancel: pending pilots go, running ones get SIGTERM and release their job to the queue");
    cl::set_usage(*cancel_command, "dilatancy-slurm cancel ARRAY_JOB_ID");
    cancel_command->add_option("ARRAY_JOB_ID", job_id, "the array job's id, as submit printed it")
        ->check(job_id_check())
        ->type_name("")
        ->required();
    // `dilatancy-slurm help`, as before the commands had --help; not listed.
    CLI::App* help_command = app.add_subcommand("help", "this text")->group("");

    const cl::Parsed parsed = cl::parse(app, argc, argv);
    if (parsed.help || help_command->parsed()) {
      const std::string text = parsed.help ? parsed.help_text
                                           : app.get_formatter()->make_help(&app, app.get_name(),
                                                                            CLI::AppFormatMode::Normal);
      std::fputs(text.c_str(), stdout);
      return 0;
    }
    if (concurrent_flag->count() > 0) flags.concurrent = concurrent;
    if (submit_command->parsed()) return submit(std::move(flags));
    return status_or_cancel(status_command->parsed() ? "status" : "cancel", job_id);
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
