#pragma once
#include <string>

namespace dilatancy::worker {

// This machine's name, for the claim, the provenance and the default worker id.
std::string host_name();

}  // namespace dilatancy::worker
