#include "log.hpp"

#include <cstdio>
#include <ctime>

namespace dilatancy::worker {

namespace {

// One fputs per line: stdio locks the stream for the call, so lines from the heartbeat
// thread and the main thread never interleave.
void write_line(const std::string& prefix, const std::string& message) {
  const std::string line = log_stamp() + " " + prefix + message + "\n";
  std::fputs(line.c_str(), stderr);
}

}  // namespace

// The same stamp as the server's (server/log_line.cpp), so their lines merge by time.
std::string log_stamp() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  tm utc{};
  gmtime_r(&now.tv_sec, &utc);
  char buf[40];
  const std::size_t k = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(buf + k, sizeof buf - k, ".%03dZ", static_cast<int>(now.tv_nsec / 1000000));
  return buf;
}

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
