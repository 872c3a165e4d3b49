#pragma once
// The HTTP routes (API.md): thin handlers that read the path, query and body, call the
// service, and write JSON. One exception handler maps every error to {"error", "field"};
// known paths with the wrong method answer 405, unknown paths 404.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <httplib.h>

#include "events.hpp"
#include "service.hpp"

namespace dilatancy::service {

// Requests from people stay under 1 MiB; a worker's result carries the engine's series, which
// grows with samples_per_cycle × cycles, so the worker routes take up to 64 MiB.
inline constexpr std::size_t kMaxBodyBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxResultBytes = std::size_t{64} << 20;

struct RouteOptions {
  std::string token;       // empty: no token required
  bool private_reads = false;  // the token is required for every /api/ route, reads too
  std::string web_dir;     // served at "/" when it exists
  std::string plotly_dir;  // node_modules/plotly.js-dist-min, served at /vendor/plotly
  int max_streams = 1024;  // open GET /api/events streams; beyond: 503 + Retry-After
  int retry_after_s = 2;   // Retry-After on 503s
  std::function<nlohmann::json()> http_status;  // the connection counters, for /api/health
};

// Equal strings in a time that does not depend on where they differ.
bool same_secret(const std::string& given, const std::string& expected);

// One route as installed: its method and its path pattern (a regex: "(\\d+)" for an id).
struct InstalledRoute {
  std::string method, pattern;
};

// Installs every route; returns them in the order installed (HEAD, which GET implies, aside),
// which `dilatancy-server --list-routes` prints for the test that holds schema/openapi.yaml to them.
std::vector<InstalledRoute> install_routes(httplib::Server& server, Service& service, EventHub& events,
                                           const RouteOptions& options);

}  // namespace dilatancy::service
