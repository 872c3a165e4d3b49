#include "dilatancy/version.hpp"

namespace dilatancy {

const BuildInfo& build_info() {
  static const BuildInfo info{DILATANCY_VERSION, DILATANCY_GIT_COMMIT, DILATANCY_BUILD_TYPE};
  return info;
}

}  // namespace dilatancy
