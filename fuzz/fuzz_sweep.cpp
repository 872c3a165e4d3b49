// libFuzzer target: bytes → dilatancy::json::parse → service::parse_sweep (POST /api/sweeps).
// Documented outcomes for bad input: InvalidParameter (400 naming the field) and ApiError (the
// job cap). Anything else — another exception type, a crash, a sanitizer report, a timeout or an
// out-of-memory — is a finding. Nothing is stored: the jobs are only expanded and validated.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "engine_json.hpp"
#include "sweep_spec.hpp"

namespace {

// A valid sweep at the cap of 100000 jobs takes 1.5 s to expand in a Release build but about
// 15 s under ASan + UBSan + coverage, past the 10 s per-input timeout: bodies whose expansion
// could exceed kFuzzMaxJobs (and stay within the cap, which parse_sweep refuses before
// expanding) are skipped. The estimate is an upper bound on the jobs a body that parses
// expands to: list lengths, and n of {"log"|"linear": [a, b, n]} as given.
constexpr double kFuzzMaxJobs = 2000;

double axis_bound(const nlohmann::json& body, const char* key) {
  if (!body.contains(key)) return 1;
  const nlohmann::json& v = body[key];
  if (v.is_array()) return static_cast<double>(v.size());
  if (v.is_number()) return v.get<double>();  // seeds: a count
  if (v.is_object() && v.size() == 1) {
    const nlohmann::json& r = v.begin().value();
    if (r.is_array() && r.size() == 3 && r[2].is_number()) return r[2].get<double>();
  }
  return 1;  // any other form is refused before expanding
}

bool too_slow_to_expand(const nlohmann::json& body) {
  if (!body.is_object()) return false;
  const double jobs = axis_bound(body, "pressure") * axis_bound(body, "gamma") *
                      axis_bound(body, "mu") * axis_bound(body, "seeds");
  return jobs > kFuzzMaxJobs && jobs <= static_cast<double>(dilatancy::service::kMaxJobsPerSweep);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json body = dilatancy::json::parse(text, "body");
    if (too_slow_to_expand(body)) return 0;
    const dilatancy::service::SweepSpec spec = dilatancy::service::parse_sweep(body);
    if (spec.jobs.empty() || spec.jobs.size() > dilatancy::service::kMaxJobsPerSweep) {
      std::fprintf(stderr, "parse_sweep accepted a sweep of %zu jobs\n", spec.jobs.size());
      std::abort();
    }
  } catch (const dilatancy::InvalidParameter&) {
    // The documented error. (Its field may be empty: {"": 1} is refused as the unknown key "".)
  } catch (const dilatancy::service::ApiError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "unexpected exception of a non-std type\n");
    std::abort();
  }
  return 0;
}
