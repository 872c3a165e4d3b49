#include "refinement_json.hpp"

#include <cmath>
#include <optional>
#include <utility>

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json optional_pair(const std::optional<std::pair<double, double>>& p) {
  return p ? Json::array({p->first, p->second}) : Json(nullptr);
}

}  // namespace

Json to_json(const CurveFeatures& c) {
  std::optional<double> gamma_c;
  if (c.gamma_c_bracket) gamma_c = std::sqrt(c.gamma_c_bracket->first * c.gamma_c_bracket->second);
  return {{"pressure", c.pressure},
          {"mu", c.mu},
          {"points", c.points},
          {"gamma_c", optional_number(gamma_c)},
          {"gamma_c_bracket", optional_pair(c.gamma_c_bracket)},
          {"gamma_c_resolved", c.gamma_c_resolved},
          {"gamma_c_note", c.gamma_c_note},
          {"peak_gamma", optional_number(c.peak_gamma)},
          {"peak_bracket", optional_pair(c.peak_bracket)},
          {"delta_phi_max", optional_number(c.delta_phi_max)},
          {"delta_phi_max_se", optional_number(c.delta_phi_max_se)},
          {"peak_resolved", c.peak_resolved},
          {"peak_note", c.peak_note}};
}

Json to_json(const Plan& plan) {
  Json decisions = Json::array();
  int jobs = 0;
  for (const Decision& d : plan.decisions) {
    jobs += d.jobs();
    decisions.push_back({{"kind", d.kind == DecisionKind::gamma ? "gamma" : "seeds"},
                         {"pressure", d.pressure},
                         {"mu", d.mu},
                         {"gamma", d.gamma},
                         {"seeds", d.seeds},
                         {"control_seeds", d.control_seeds},
                         {"jobs", d.jobs()},
                         {"reason", d.reason}});
  }
  return {{"outcome", to_string(plan.outcome)},
          {"reason", plan.reason},
          {"estimated_cpu_s", plan.estimated_cpu_s},
          {"jobs", jobs},
          {"decisions", std::move(decisions)}};
}

}  // namespace dilatancy::service
