#include "launcher.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "dilatancy/errors.hpp"
#include "process.hpp"

namespace dilatancy::slurm {

namespace {

constexpr double kProgramTimeoutS = 60;  // slurmctld answers in milliseconds when it is up

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

void check_name(const std::optional<std::string>& v, const char* field) {
  if (!v) return;
  bool ok = !v->empty() && v->size() <= 64;
  for (char c : *v) ok = ok && is_name_char(c);
  if (!ok)
    throw InvalidParameter(field, "must be 1 to 64 characters of letters, digits, '_', '-', '.', got '" + *v + "'");
}

// Paths go into the batch script inside single quotes; these characters never need escaping
// there and cannot end the quote.
void check_path(const std::string& v, const char* field) {
  bool ok = !v.empty() && v.size() <= 1024 && v[0] == '/';
  for (char c : v) ok = ok && (is_name_char(c) || c == '/' || c == '+' || c == ',' || c == '=' || c == '@');
  if (!ok)
    throw InvalidParameter(field, "must be an absolute path of letters, digits and _-.+,=@/ (at most 1024), got '" +
                                      v + "'");
}

void check_server(const std::string& v) {
  const auto bad = [&] {
    return InvalidParameter("server", "must be http://HOST:PORT or https://HOST:PORT as the compute nodes reach it, got '" +
                                          v + "'");
  };
  std::string rest;
  if (v.rfind("http://", 0) == 0) rest = v.substr(7);
  else if (v.rfind("https://", 0) == 0) rest = v.substr(8);
  else throw bad();
  if (rest.empty() || rest.size() > 255) throw bad();
  for (char c : rest)
    if (!(is_name_char(c) || c == ':' || c == '[' || c == ']')) throw bad();
}

std::optional<long long> whole(const std::string& s) {
  long long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || p != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}

std::string two(long long v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%02lld", v);
  return buf;
}

std::string slurm_time(double seconds) {
  const auto s = static_cast<long long>(seconds);
  return std::to_string(s / 86400) + "-" + two(s / 3600 % 24) + ":" + two(s / 60 % 60) + ":" + two(s % 60);
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }  // validated: no quote inside

std::string describe(const ProgramRun& r, const std::string& what) {
  if (!r.started) return what + ": " + r.err;
  if (r.timed_out) return what + ": no answer within " + std::to_string(static_cast<int>(kProgramTimeoutS)) + " s";
  std::string err = r.err;
  while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
  return what + " failed (exit " + std::to_string(r.exit_code) + "): " + err;
}

bool says_unknown_job(const ProgramRun& r) {
  return r.err.find("Invalid job id") != std::string::npos;
}

}  // namespace

double parse_time_limit(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return InvalidParameter("time_limit", why + "; Slurm's forms M, M:S, H:M:S, D-H, D-H:M, D-H:M:S, from 1 minute to 365 days, got '" +
                                              text + "'");
  };
  if (text.empty() || text.size() > 32) throw bad("must not be empty");
  long long days = 0;
  std::string clock = text;
  const auto dash = text.find('-');
  bool with_days = false;
  if (dash != std::string::npos) {
    const auto d = whole(text.substr(0, dash));
    if (!d) throw bad("malformed days");
    days = *d;
    clock = text.substr(dash + 1);
    with_days = true;
  }
  const auto parts = split(clock, ':');
  std::vector<long long> v;
  for (const std::string& p : parts) {
    const auto n = whole(p);
    if (!n) throw bad("malformed");
    v.push_back(*n);
  }
  long long seconds = 0;
  if (with_days) {  // D-H, D-H:M, D-H:M:S
    if (v.empty() || v.size() > 3) throw bad("malformed");
    seconds = days * 86400 + v[0] * 3600 + (v.size() > 1 ? v[1] * 60 : 0) + (v.size() > 2 ? v[2] : 0);
  } else if (v.size() == 1) {  // M
    seconds = v[0] * 60;
  } else if (v.size() == 2) {  // M:S
    seconds = v[0] * 60 + v[1];
  } else if (v.size() == 3) {  // H:M:S
    seconds = v[0] * 3600 + v[1] * 60 + v[2];
  } else {
    throw bad("malformed");
  }
  if (seconds < kMinTimeLimitS || seconds > kMaxTimeLimitS) throw bad("out of range");
  return static_cast<double>(seconds);
}

double pilot_reserve_s(double time_limit_s) { return std::min(300.0, std::max(20.0, time_limit_s / 10)); }

void validate(const PilotSpec& s) {
  if (s.pilots < 1 || s.pilots > kMaxPilots)
    throw InvalidParameter("pilots", "must be an integer in [1, " + std::to_string(kMaxPilots) + "], got " +
                                         std::to_string(s.pilots));
  if (s.concurrent && (*s.concurrent < 1 || *s.concurrent > s.pilots))
    throw InvalidParameter("concurrent", "must be an integer in [1, pilots = " + std::to_string(s.pilots) +
                                             "], got " + std::to_string(*s.concurrent));
  parse_time_limit(s.time_limit);
  if (s.cpus_per_task < 1 || s.cpus_per_task > kMaxCpusPerTask)
    throw InvalidParameter("cpus_per_task", "must be an integer in [1, " + std::to_string(kMaxCpusPerTask) +
                                                "], got " + std::to_string(s.cpus_per_task));
  check_name(s.partition, "partition");
  check_name(s.account, "account");
  check_server(s.server);
  if (s.token_file) check_path(*s.token_file, "token_file");
  check_path(s.worker_bin, "worker_bin");
  check_path(s.dir, "dir");
}

std::string batch_script(const PilotSpec& s) {
  const double limit = parse_time_limit(s.time_limit);
  const double budget = limit - pilot_reserve_s(limit);
  char budget_text[32];
  std::snprintf(budget_text, sizeof budget_text, "%.0f", budget);
  std::string out =
      "#!/bin/bash\n"
      "# A dilatancy pilot (written by dilatancy-slurm): one dilatancy-worker that claims jobs from\n"
      "# the server until none is left or its time runs low. It claims only jobs estimated to end\n"
      "# within its budget (the time limit less " + slurm_time(pilot_reserve_s(limit)) + " kept to exit); on\n"
      "# scancel or the time limit it gets SIGTERM and releases the job in flight.\n"
      "exec " + quoted(s.worker_bin) + " --server " + quoted(s.server) + " --exit-when-idle --time-budget-s " +
      budget_text;
  if (s.token_file) out += " --token-file " + quoted(*s.token_file);
  // One job at a time on all of the task's CPUs.
  if (s.cpus_per_task > 1) out += " --threads " + std::to_string(s.cpus_per_task);
  out += "\n";
  return out;
}

std::vector<std::string> sbatch_argv(const PilotSpec& s, const std::string& script_path) {
  std::vector<std::string> argv = {
      "sbatch",
      "--parsable",
      "--array=1-" + std::to_string(s.pilots) + "%" + std::to_string(s.concurrent.value_or(s.pilots)),
      "--time=" + slurm_time(parse_time_limit(s.time_limit)),
      "--cpus-per-task=" + std::to_string(s.cpus_per_task),
      "--ntasks=1",
      "--job-name=dilatancy-pilot",
      "--output=" + s.dir + "/pilot-%A_%a.log",
      "--chdir=" + s.dir,
  };
  if (s.partition) argv.push_back("--partition=" + *s.partition);
  if (s.account) argv.push_back("--account=" + *s.account);
  argv.push_back(script_path);
  return argv;
}

Submitted submit(const PilotSpec& spec) {
  validate(spec);
  if (::mkdir(spec.dir.c_str(), 0700) != 0 && errno != EEXIST)
    throw SlurmError("cannot create " + spec.dir + ": " + std::strerror(errno));
  // One script per submission, written whole before sbatch reads it (sbatch copies it).
  static std::atomic<int> counter{0};  // the server may submit from several request threads
  Submitted out;
  const std::string tmp = spec.dir + "/pilot-" + std::to_string(::getpid()) + "-" + std::to_string(++counter) + ".sh";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << batch_script(spec);
    if (!f.flush()) throw SlurmError("cannot write " + tmp);
  }
  ::chmod(tmp.c_str(), 0700);
  const ProgramRun r = run_program(sbatch_argv(spec, tmp), kProgramTimeoutS, {"DILATANCY_TOKEN"});
  if (!r.started || r.timed_out || r.exit_code != 0) throw SlurmError(describe(r, "sbatch"));
  // --parsable: "ID" or "ID;CLUSTER".
  std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
  if (!whole(id)) throw SlurmError("sbatch answered '" + r.out + "', not a job id");
  out.array_job_id = id;
  out.script_path = spec.dir + "/pilot-" + id + ".sh";
  if (std::rename(tmp.c_str(), out.script_path.c_str()) != 0) out.script_path = tmp;
  return out;
}

void check_job_id(const std::string& id) {
  if (!whole(id) || id.size() > 18) throw InvalidParameter("id", "must be a Slurm job id (digits), got '" + id + "'");
}

std::vector<PilotState> parse_scontrol(const std::string& text) {
  std::vector<PilotState> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::map<std::string, std::string> kv;
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      const auto eq = w.find('=');
      if (eq != std::string::npos) kv.emplace(w.substr(0, eq), w.substr(eq + 1));
    }
    if (!kv.count("JobId")) continue;
    PilotState p;
    const std::string array = kv.count("ArrayJobId") ? kv["ArrayJobId"] : "";
    const std::string task = kv.count("ArrayTaskId") ? kv["ArrayTaskId"] : "";
    p.job_id = array.empty() || task.empty() ? kv["JobId"]
               : whole(task)                 ? array + "_" + task
                                             : array + "_[" + task + "]";
    p.state = kv["JobState"];
    p.node = kv["NodeList"] == "(null)" ? "" : kv["NodeList"];
    p.run_time = kv["RunTime"];
    p.reason = kv["Reason"];
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<PilotState> status(const std::string& id) {
  check_job_id(id);
  const ProgramRun r = run_program({"scontrol", "-o", "show", "job", id}, kProgramTimeoutS);
  if (!r.started || r.timed_out || r.exit_code != 0)
    throw SlurmError(describe(r, "scontrol"), says_unknown_job(r));
  return parse_scontrol(r.out);
}

void cancel(const std::string& id) {
  check_job_id(id);
  const ProgramRun r = run_program({"scancel", id}, kProgramTimeoutS);
  if (!r.started || r.timed_out || r.exit_code != 0) throw SlurmError(describe(r, "scancel"), says_unknown_job(r));
}

}  // namespace dilatancy::slurm
