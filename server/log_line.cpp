#include "log_line.hpp"

#include <cstdarg>
#include <cstdio>
#include <ctime>

namespace dilatancy::service {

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

void log_line(const char* fmt, ...) {
  std::string line = log_stamp() + " dilatancy-server: ";
  va_list args;
  va_start(args, fmt);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  if (n > 0) {
    const std::size_t at = line.size();
    line.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(line.data() + at, static_cast<std::size_t>(n) + 1, fmt, again);
    line.resize(at + static_cast<std::size_t>(n));
  }
  va_end(again);
  if (line.empty() || line.back() != '\n') line += '\n';
  std::fputs(line.c_str(), stderr);
}

}  // namespace dilatancy::service
