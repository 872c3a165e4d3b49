#include "dilatancy/version.hpp"

#include "dilatancy_build_info.hpp"  // generated: DILATANCY_VERSION, _GIT_COMMIT, _BUILD_TYPE

namespace dilatancy {

const BuildInfo& build_info() {
  static const BuildInfo info{DILATANCY_VERSION, DILATANCY_GIT_COMMIT, DILATANCY_BUILD_TYPE};
  return info;
}

}  // namespace dilatancy
