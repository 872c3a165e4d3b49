#pragma once
// Named parameter sets shared by `dilatancy-run --preset NAME` and the sweep service
// (`GET /api/presets`, a sweep's "preset"). A preset sets some ParamSpec keys; every other key
// keeps its ProtocolParams default, and explicit flags or "params" override the preset.
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "dilatancy/params.hpp"

namespace dilatancy {

struct Preset {
  const char* name;
  const char* description;
  std::vector<std::pair<const char*, double>> values;  // ParamSpec key → value
};

std::span<const Preset> presets();
const Preset* find_preset(std::string_view name);

// The defaults with the preset applied; throws InvalidParameter("preset", …) naming the
// known presets when `name` is unknown.
ProtocolParams preset_params(std::string_view name);

}  // namespace dilatancy
