#include "stop_signal.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <algorithm>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <unistd.h>

namespace dilatancy::worker {

namespace {

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free atomic");

std::atomic<int> g_signal{0};  // the signal that asked for the stop; 0 before any
int g_pipe[2] = {-1, -1};      // written once per signal, never drained: stays readable

void on_stop_signal(int sig) {
  const int saved_errno = errno;
  int expected = 0;
  g_signal.compare_exchange_strong(expected, sig);
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = write(g_pipe[1], &byte, 1);  // non-blocking; full is fine
  errno = saved_errno;
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

void install_stop_handlers() {
  if (g_pipe[0] >= 0) return;
  if (pipe2(g_pipe, O_NONBLOCK | O_CLOEXEC) != 0) g_pipe[0] = g_pipe[1] = -1;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() noexcept { return g_signal.load() != 0; }

const char* stop_signal_name() noexcept {
  switch (g_signal.load()) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    default: return "";
  }
}

bool sleep_unless_stopped(double seconds) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(
                                           std::chrono::duration<double>(seconds));
  while (!stop_requested()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now());
    if (left.count() <= 0) return true;
    if (g_pipe[0] < 0) {
      // No pipe (pipe2 failed): fall back to short naps, still prompt enough.
      usleep(static_cast<useconds_t>(std::min<long long>(left.count(), 50) * 1000));
      continue;
    }
    pollfd p{g_pipe[0], POLLIN, 0};
    // The pipe is never drained, so a signal that came before this poll still wakes it.
    poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 60'000)));
  }
  return false;
}

StopSignalsBlocked::StopSignalsBlocked() {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, &saved_);
}

StopSignalsBlocked::~StopSignalsBlocked() {
  pthread_sigmask(SIG_SETMASK, &saved_, nullptr);
}

}  // namespace dilatancy::worker
