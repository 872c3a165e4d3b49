#pragma once
// The HTTP routes (API.md): thin handlers that read the path, query and body, call the
// service, and write JSON. One exception handler maps every error to {"error", "field"};
// known paths with the wrong method answer 405, unknown paths 404.
#include <optional>
#include <string>

#include <httplib.h>

#include "events.hpp"
#include "service.hpp"

namespace dilatancy::service {

// Requests from people stay under 1 MiB; a worker's result carries the engine's series, which
// grows with samples_per_cycle × cycles, so the worker routes take up to 64 MiB.
inline constexpr std::size_t kMaxBodyBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxResultBytes = std::size_t{64} << 20;

struct RouteOptions {
  std::string token;    // empty: no token required
  std::string web_dir;     // served at "/" when it exists
  std::string plotly_dir;  // node_modules/plotly.js-dist-min, served at /vendor/plotly
};

void install_routes(httplib::Server& server, Service& service, EventHub& events,
                    const RouteOptions& options);

}  // namespace dilatancy::service
