#pragma once
// One line per event on stderr, prefixed with the worker's id: local workers share the
// server's stderr, so the id says whose line it is. --quiet keeps the errors only.
#include <string>

namespace dilatancy::worker {

class Log {
 public:
  Log(std::string worker_id, bool quiet) : prefix_("dilatancy-worker " + worker_id + ": "), quiet_(quiet) {}
  void info(const std::string& message) const;   // dropped with --quiet
  void error(const std::string& message) const;  // always written

 private:
  std::string prefix_;
  bool quiet_;
};

std::string format_seconds(double s);  // "0.5", "12.3", "3600"

}  // namespace dilatancy::worker
