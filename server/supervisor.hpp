#pragma once
// The server's local workers: started as child processes, restarted when one dies, stopped
// with SIGTERM (then SIGKILL after a grace period) when the server stops. Each child has
// PR_SET_PDEATHSIG = SIGTERM, so it also ends when the server is killed without warning.
// PDEATHSIG follows the forking *thread*, so every fork happens on the supervisor's own
// thread, which lives until stop().
#include <atomic>
#include <mutex>
#include <string>
#include <sys/types.h>
#include <thread>
#include <vector>

namespace dilatancy::service {

struct WorkerCommand {
  std::string program;             // the dilatancy-worker binary
  std::vector<std::string> args;   // without the --id, which the supervisor adds
  std::string token;               // passed in the environment, not on the command line
};

class Supervisor {
 public:
  Supervisor(WorkerCommand command, int count, bool quiet);
  ~Supervisor();

  void start();
  void stop(double grace_s);  // idempotent
  std::vector<pid_t> pids();

 private:
  struct Child {
    std::string id;
    pid_t pid = -1;
    double started = 0;     // steady seconds
    double restart_at = 0;  // when a dead one may start again
    int quick_deaths = 0;   // deaths within seconds of starting, for the backoff
  };
  void run();
  pid_t spawn(const std::string& id);

  WorkerCommand command_;
  bool quiet_;
  std::vector<Child> children_;
  std::mutex mutex_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
  double grace_s_ = 5;
  bool stopped_ = false;
};

}  // namespace dilatancy::service
