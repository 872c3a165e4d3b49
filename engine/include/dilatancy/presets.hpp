#pragma once
// Named parameter sets shared by `dilatancy-run --preset NAME` and the sweep service
// (`GET /api/presets`, a sweep's "preset"). A preset sets some ParamSpec keys; every other key
// keeps its ProtocolParams default, and explicit flags or "params" override the preset.
#include <limits>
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
  // Measured by the accuracy–cost study (scripts/study.sh; docs/presets.md, "Presets"): CPU seconds of
  // one job on one core of the development machine (0: not measured), and the error of δφ
  // (NaN: not measured) — for all but the study's most accurate preset, the largest |δφ − δφ_ref|
  // over the study's reference points; for that one, the largest standard error of its δφ.
  double seconds_per_job = 0;
  double measured_error = std::numeric_limits<double>::quiet_NaN();
  const char* error_basis = "";  // what measured_error is, in words
};

std::span<const Preset> presets();
const Preset* find_preset(std::string_view name);

// The defaults with the preset applied; throws InvalidParameter("preset", …) naming the
// known presets when `name` is unknown.
ProtocolParams preset_params(std::string_view name);

}  // namespace dilatancy
