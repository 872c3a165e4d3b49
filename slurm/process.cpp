#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace dilatancy::slurm {

namespace {

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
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

  const pid_t pid = ::fork();
  if (pid == 0) {
    int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    for (const std::string& name : drop_env) ::unsetenv(name.c_str());
    ::execvp(args[0], args.data());
    const int e = errno;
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
