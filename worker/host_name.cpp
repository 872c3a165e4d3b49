#include "host_name.hpp"

#include <climits>
#include <unistd.h>

namespace dilatancy::worker {

std::string host_name() {
  char buf[HOST_NAME_MAX + 1] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown";
  return buf;
}

}  // namespace dilatancy::worker
