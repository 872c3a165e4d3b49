#include "dilatancy/test_hooks.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <numbers>
#include <cstdlib>
#include <string>

#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"

namespace dilatancy {

namespace {

const char* variable(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

double number_of(const char* name, const char* text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw InvalidParameter(name, std::string("must be a number, got '") + text + "'");
  return v;
}

}  // namespace

TestHooks test_hooks_from_environment() {
  TestHooks hooks;
  if (const char* at = variable("DILATANCY_TEST_HOLD_AT")) {
    hooks.hold_at = number_of("DILATANCY_TEST_HOLD_AT", at);
    if (!(hooks.hold_at > 0 && hooks.hold_at < 1))
      throw InvalidParameter("DILATANCY_TEST_HOLD_AT",
                             std::string("must be a progress fraction in (0, 1), got '") + at + "'");
  }
  if (const char* file = variable("DILATANCY_TEST_HOLD_RELEASE")) {
    if (hooks.hold_at == 0)
      throw InvalidParameter("DILATANCY_TEST_HOLD_RELEASE", "needs DILATANCY_TEST_HOLD_AT");
    hooks.hold_release_file = file;
  }
  if (const char* k = variable("DILATANCY_TEST_SHORTEN")) {
    const double v = number_of("DILATANCY_TEST_SHORTEN", k);
    if (v != std::floor(v) || v < 1 || v > 1000)
      throw InvalidParameter("DILATANCY_TEST_SHORTEN", std::string("must be an integer in [1, 1000], got '") + k + "'");
    hooks.shorten = static_cast<int>(v);
  }
  return hooks;
}

ProtocolParams shortened_for_test(const ProtocolParams& params, int shorten) {
  ProtocolParams p = params;
  if (shorten <= 1) return p;
  const auto fewer = [shorten](long long steps) { return steps > 0 ? std::max<long long>(1, steps / shorten) : 0; };
  // The growth is kept: its rate sets the overlaps it makes, and ten times faster it blows up
  // a 400-disk packing (unstable at step 93); it is a small share of a run anyway.
  p.relax_max_steps = fewer(p.relax_max_steps);
  p.relax_min_steps = fewer(p.relax_min_steps);
  p.pressure_ramp_steps = fewer(p.pressure_ramp_steps);
  // A cycle keeps at least 20 steps and one step a sample (validate's own floors), and the walls
  // move at most a quarter of the skin a step (validate refuses half: a large γ0,eff driven
  // faster heats the packing until the energy check stops it). Never slower than asked.
  const double min_steps_per_cycle = std::max(20, p.samples_per_cycle);
  double fastest = 1.0 / (p.dt * min_steps_per_cycle);
  const double amplitude = p.gamma * protocol_wall_disks(p.n, p.phi_ini) / 2;
  if (amplitude > 0) fastest = std::min(fastest, 0.25 * p.skin / (amplitude * 2 * std::numbers::pi * p.dt));
  p.frequency = std::max(p.frequency, std::min(p.frequency * shorten, fastest));
  return p;
}

}  // namespace dilatancy
