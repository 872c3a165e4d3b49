#pragma once
// One line per event on stderr, prefixed with a UTC timestamp and the worker's id
// ("2026-12-17T18:40:01.234Z dilatancy-worker local-1: claimed job 7 (attempt 1)"): local
// workers share the server's stderr, so the id says whose line it is, and the stamp (the
// server's too) says when. --quiet keeps the errors only.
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
std::string log_stamp();                // now, UTC: "2026-12-17T18:40:01.234Z"

}  // namespace dilatancy::worker
