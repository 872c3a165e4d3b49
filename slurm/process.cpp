#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string_view>

extern char** environ;

namespace dilatancy::slurm {

namespace {

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// The child's environment, built before the fork: this process's own without the variables
// named in `drop`. (unsetenv between fork and exec is not async-signal-safe: in the
// multithreaded server another thread may have held the environment's lock at the fork.)
std::vector<std::string> environment_without(const std::vector<std::string>& drop) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view entry(*e);
    const std::string_view name = entry.substr(0, entry.find('='));
    if (std::find(drop.begin(), drop.end(), name) == drop.end()) env.emplace_back(entry);
  }
  return env;
}

// The paths execvp would try for `program`, resolved before the fork so that the child only
// calls execve: `program` itself when it names a path, else each PATH entry in order (an
// empty entry is the current directory; glibc's default without PATH is /bin:/usr/bin).
std::vector<std::string> exec_candidates(const std::string& program) {
  if (program.find('/') != std::string::npos) return {program};
  const char* path = std::getenv("PATH");
  const std::string_view dirs = path ? path : "/bin:/usr/bin";
  std::vector<std::string> out;
  std::size_t from = 0;
  while (true) {
    const std::size_t colon = dirs.find(':', from);
    const std::string_view dir = dirs.substr(from, colon == std::string_view::npos ? std::string_view::npos : colon - from);
    out.push_back((dir.empty() ? std::string(".") : std::string(dir)) + "/" + program);
    if (colon == std::string_view::npos) break;
    from = colon + 1;
  }
  return out;
}

}  // namespace

ProgramRun run_program(const std::vector<std::string>& argv, double timeout_s,
                       const std::vector<std::string>& drop_env) {
  ProgramRun run;
  int out[2] = {-1, -1}, err[2] = {-1, -1}, exec_fail[2] = {-1, -1};
  if (argv.empty() || ::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0 ||
      ::pipe2(exec_fail, O_CLOEXEC) != 0) {
    for (int* fd : {&out[0], &out[1], &err[0], &err[1], &exec_fail[0], &exec_fail[1]}) close_fd(*fd);
    run.started = false;
    run.err = "cannot create pipes: " + std::string(std::strerror(errno));
    return run;
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // Everything the child needs is built here; between fork and exec it makes system calls only.
  std::vector<std::string> env = environment_without(drop_env);
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::vector<std::string> candidates = exec_candidates(argv[0]);
  std::vector<const char*> paths;
  for (const std::string& c : candidates) paths.push_back(c.c_str());

  const pid_t pid = ::fork();
  if (pid == 0) {
    int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    // execvp's search: go on past a directory without the program, remember a permission
    // error, stop at any other error.
    int e = ENOENT;
    bool denied = false;
    for (const char* path : paths) {
      ::execve(path, args.data(), envp.data());
      e = errno;
      if (e == EACCES) {
        denied = true;
      } else if (e != ENOENT && e != ENOTDIR && e != ESTALE && e != ENODEV && e != ETIMEDOUT) {
        break;
      }
    }
    if (denied && (e == ENOENT || e == ENOTDIR || e == ESTALE || e == ENODEV || e == ETIMEDOUT)) e = EACCES;
    (void)!::write(exec_fail[1], &e, sizeof e);
    ::_exit(127);
  }
  close_fd(out[1]);
  close_fd(err[1]);
  close_fd(exec_fail[1]);
  if (pid < 0) {
    for (int* fd : {&out[0], &err[0], &exec_fail[0]}) close_fd(*fd);
    run.started = false;
    run.err = "cannot fork: " + std::string(std::strerror(errno));
    return run;
  }
  int exec_errno = 0;
  if (::read(exec_fail[0], &exec_errno, sizeof exec_errno) == sizeof exec_errno) {
    run.started = false;
    run.err = "cannot run " + argv[0] + ": " + std::strerror(exec_errno);
  }
  close_fd(exec_fail[0]);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (out[0] >= 0 || err[0] >= 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      run.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
    const int n = ::poll(fds, 2, static_cast<int>(left.count()));
    if (n < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        std::string& to = i == 0 ? run.out : run.err;
        if (to.size() < (std::size_t{16} << 20)) to.append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        close_fd(i == 0 ? out[0] : err[0]);
      }
    }
  }
  close_fd(out[0]);
  close_fd(err[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (run.started && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  return run;
}

}  // namespace dilatancy::slurm
