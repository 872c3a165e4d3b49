#include "log.hpp"

#include <cstdio>

namespace dilatancy::worker {

namespace {

// One fputs per line: stdio locks the stream for the call, so lines from the heartbeat
// thread and the main thread never interleave.
void write_line(const std::string& prefix, const std::string& message) {
  const std::string line = prefix + message + "\n";
  std::fputs(line.c_str(), stderr);
}

}  // namespace

void Log::info(const std::string& message) const {
  if (!quiet_) write_line(prefix_, message);
}

void Log::error(const std::string& message) const { write_line(prefix_, message); }

std::string format_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.3g" : "%.1f", s);
  return buf;
}

}  // namespace dilatancy::worker
