#include "supervisor.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <string_view>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "log_line.hpp"

extern char** environ;

namespace dilatancy::service {

namespace {
double steady_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// The child's environment: the server's own, with DILATANCY_TOKEN replaced by the token when
// there is one. Built in the parent: setenv after fork in a multithreaded process may
// deadlock on a lock another thread held at the fork, or allocate (issue 15).
std::vector<std::string> child_environment(const std::string& token) {
  constexpr std::string_view kToken = "DILATANCY_TOKEN=";
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    if (!token.empty() && std::string_view(*e).starts_with(kToken)) continue;
    env.emplace_back(*e);
  }
  if (!token.empty()) env.push_back(std::string(kToken) + token);
  return env;
}
}  // namespace

Supervisor::Supervisor(WorkerCommand command, int count, bool quiet) : command_(std::move(command)), quiet_(quiet) {
  for (int k = 0; k < count; ++k) children_.push_back({"local-" + std::to_string(k + 1)});
}

Supervisor::~Supervisor() { stop(grace_s_); }

void Supervisor::start() {
  if (children_.empty()) return;
  thread_ = std::thread([this] { run(); });
}

pid_t Supervisor::spawn(const std::string& id) {
  std::vector<std::string> args{command_.program};
  args.insert(args.end(), command_.args.begin(), command_.args.end());
  args.push_back("--id");
  args.push_back(id);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = child_environment(command_.token);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec (raw system calls: no allocation, no
    // locks another thread might have held at the fork). argv and envp were built above.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(0);  // the server died before prctl took effect
    // The worker must not hold the server's listening socket or database open.
    close_range(3, ~0U, 0);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // the server blocks SIGTERM for its signal thread
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  if (pid < 0) log_line("fork: %s", std::strerror(errno));
  return pid;
}

void Supervisor::run() {
  while (!stopping_) {
    {
      std::lock_guard lock(mutex_);
      const double now = steady_now();
      for (Child& c : children_) {
        if (c.pid > 0) {
          int status = 0;
          if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
            if (!quiet_)
              log_line("worker %s (pid %d) %s %d; restarting", c.id.c_str(), c.pid,
                       WIFSIGNALED(status) ? "killed by signal" : "exited with",
                       WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
            c.quick_deaths = now - c.started < 5 ? c.quick_deaths + 1 : 0;
            // A worker that dies at once (a broken binary) is retried ever more slowly.
            c.restart_at = now + std::min(30.0, 0.5 * (1 << std::min(c.quick_deaths, 6)));
            c.pid = -1;
          }
        }
        if (c.pid <= 0 && now >= c.restart_at) {
          c.pid = spawn(c.id);
          c.started = now;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // Stopping: SIGTERM, then SIGKILL whatever is left after the grace period. Still on the
  // forking thread, so PDEATHSIG cannot fire early.
  std::lock_guard lock(mutex_);
  for (Child& c : children_)
    if (c.pid > 0) kill(c.pid, SIGTERM);
  const double deadline = steady_now() + grace_s_;
  for (Child& c : children_) {
    while (c.pid > 0) {
      if (waitpid(c.pid, nullptr, WNOHANG) == c.pid) {
        c.pid = -1;
        break;
      }
      if (steady_now() > deadline) {
        kill(c.pid, SIGKILL);
        waitpid(c.pid, nullptr, 0);
        c.pid = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

void Supervisor::stop(double grace_s) {
  if (stopped_) return;
  stopped_ = true;
  grace_s_ = grace_s;
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

std::vector<pid_t> Supervisor::pids() {
  std::lock_guard lock(mutex_);
  std::vector<pid_t> out;
  for (const Child& c : children_)
    if (c.pid > 0) out.push_back(c.pid);
  return out;
}

}  // namespace dilatancy::service
