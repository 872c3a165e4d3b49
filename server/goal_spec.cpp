#include "goal_spec.hpp"

#include <cmath>
#include <string>

#include "dilatancy/errors.hpp"
#include "object_reader.hpp"
#include "spec_values.hpp"

namespace dilatancy::service {

namespace {

double positive(const json::ObjectReader& r, const char* key, double lo, double hi, bool open_lo) {
  const double v = r.number(key);
  if (!std::isfinite(v) || (open_lo ? v <= lo : v < lo) || v > hi)
    throw InvalidParameter(r.field(key), std::string("must be in ") + (open_lo ? "(" : "[") + number_text(lo) + ", " +
                                             number_text(hi) + "], got " + number_text(v));
  return v;
}

}  // namespace

Goal parse_goal(const nlohmann::json& body) {
  const json::ObjectReader r(body, "goal",
                             {"delta_phi_error", "gamma_resolution", "budget_cpu_s", "max_seeds", "z", "max_rounds"});
  Goal g;
  // null is "not set", as leaving the key out (a client's None).
  const auto given = [&](const char* key) { return r.has(key) && !body[key].is_null(); };
  if (given("delta_phi_error")) g.delta_phi_error = positive(r, "delta_phi_error", 0, 1, true);
  if (given("gamma_resolution")) g.gamma_resolution = positive(r, "gamma_resolution", kMinGammaResolution, 1e6, false);
  if (given("budget_cpu_s")) g.budget_cpu_s = positive(r, "budget_cpu_s", 0, 1e12, true);
  if (given("z")) g.z = positive(r, "z", 0, 10, true);
  if (given("max_seeds")) g.max_seeds = static_cast<int>(r.integer("max_seeds", 2, kMaxGoalSeeds));
  if (given("max_rounds")) g.max_rounds = static_cast<int>(r.integer("max_rounds", 1, kMaxGoalRounds));
  if (!g.delta_phi_error && !g.gamma_resolution)
    throw InvalidParameter("goal", "names nothing to reach: give delta_phi_error (a between-seed error of δφ, in "
                                   "(0, 1]) or gamma_resolution (a factor of γ0,eff, in [1.01, 1e6]), or both");
  return g;
}

nlohmann::json to_json(const Goal& g) {
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"delta_phi_error", opt(g.delta_phi_error)},
          {"gamma_resolution", opt(g.gamma_resolution)},
          {"budget_cpu_s", opt(g.budget_cpu_s)},
          {"max_seeds", g.max_seeds},
          {"z", g.z},
          {"max_rounds", g.max_rounds}};
}

}  // namespace dilatancy::service
