#pragma once
// SIGTERM/SIGINT ask the worker to stop. The server also uses SIGTERM (via PR_SET_PDEATHSIG)
// to tell a local worker that the server died, so every wait in the worker must notice the
// request at once: waits go through sleep_unless_stopped, which wakes on a self-pipe.
#include <csignal>

namespace dilatancy::worker {

// Installs the handlers (once; later calls do nothing) and ignores SIGPIPE, so a write to a
// socket the server closed is an error return rather than the end of the process.
void install_stop_handlers();

bool stop_requested() noexcept;
const char* stop_signal_name() noexcept;  // "SIGTERM", "SIGINT", or "" before any

// Waits `seconds`; returns false as soon as a stop is requested (at once if one already was).
bool sleep_unless_stopped(double seconds);

// While alive, the calling thread does not take SIGTERM/SIGINT; threads it starts inherit
// that. The engine and heartbeat threads are started under one, so the signals land on the
// main thread and never interrupt their system calls.
class StopSignalsBlocked {
 public:
  StopSignalsBlocked();
  ~StopSignalsBlocked();
  StopSignalsBlocked(const StopSignalsBlocked&) = delete;
  StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

 private:
  sigset_t saved_;
};

}  // namespace dilatancy::worker
