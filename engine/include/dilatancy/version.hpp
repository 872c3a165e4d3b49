#pragma once
// What built this engine, for the provenance of every result.
#include <string>

namespace dilatancy {

struct BuildInfo {
  std::string version;     // engine version; part of a job's identity
  std::string git_commit;  // "unknown" when built outside a git checkout
  std::string build_type;  // CMake build type, "-native" appended for native-tuned builds
};

const BuildInfo& build_info();

}  // namespace dilatancy
