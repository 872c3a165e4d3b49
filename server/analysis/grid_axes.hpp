#pragma once
// The axes of a sweep's grid, named once (issue 31): every job is a point (P̂, μ, γ0,eff) and a
// seed; the results are grouped over seeds in this order. The other engine parameters are a
// sweep's fixed "params".
#include <array>
#include <string_view>

namespace dilatancy::service {

inline constexpr std::array<const char*, 3> kGridAxes = {"pressure", "mu", "gamma"};

inline bool is_grid_axis(std::string_view key) {
  for (const char* a : kGridAxes)
    if (key == a) return true;
  return false;
}

// An axis or the seed: what a sweep varies, so never one of its "params".
inline bool is_swept(std::string_view key) { return is_grid_axis(key) || key == "seed"; }

}  // namespace dilatancy::service
