#include "phi_ini_dependence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <utility>

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

// Values equal to 9 significant digits are one (as the claims checker groups them).
std::string key_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

struct Curve {
  double pressure = 0, mu = 0;
  Json points = Json::array();
};

// Per (P̂, μ): each seed's φ0 (the first seen; every job of a seed shares its packing), then
// the mean and the between-seed standard error.
struct Phi0 {
  double mean = std::nan(""), se = std::nan("");
  int seeds = 0;
};

std::map<std::pair<std::string, std::string>, Phi0> phi0_by_curve(const PhiIniCampaign& c) {
  std::map<std::pair<std::string, std::string>, std::map<long long, double>> per_seed;
  for (const auto* list : {&c.rows, &c.controls})
    for (const ClaimResult& r : *list)
      if (std::isfinite(r.phi0)) per_seed[{key_of(r.pressure), key_of(r.mu)}].try_emplace(r.seed, r.phi0);
  std::map<std::pair<std::string, std::string>, Phi0> out;
  for (const auto& [key, seeds] : per_seed) {
    Phi0 p;
    p.seeds = static_cast<int>(seeds.size());
    double sum = 0;
    for (const auto& [seed, v] : seeds) sum += v;
    p.mean = sum / p.seeds;
    if (p.seeds > 1) {
      double var = 0;
      for (const auto& [seed, v] : seeds) var += (v - p.mean) * (v - p.mean);
      p.se = std::sqrt(var / (p.seeds - 1) / p.seeds);
    }
    out[key] = p;
  }
  return out;
}

}  // namespace

Json campaign_shape(const Json& definition) {
  Json shape = definition;
  if (!shape.is_object()) return shape;
  shape.erase("name");
  for (const char* part : {"fidelity", "params"})
    if (shape.contains(part) && shape[part].is_object()) shape[part].erase("phi_ini");
  if (shape.contains("parts") && shape["parts"].is_array())
    for (Json& p : shape["parts"])
      if (p.is_object()) p.erase("figure");
  return shape;
}

Json phi_ini_dependence(const std::vector<PhiIniCampaign>& campaigns, const ClaimOptions& options) {
  std::vector<const PhiIniCampaign*> kept;
  std::set<std::string> seen;
  for (const PhiIniCampaign& c : campaigns)
    if (seen.insert(key_of(c.phi_ini)).second) kept.push_back(&c);
  std::stable_sort(kept.begin(), kept.end(), [](auto* a, auto* b) { return a->phi_ini < b->phi_ini; });

  Json list = Json::array();
  std::map<std::pair<double, double>, Curve> curves;  // by the first-seen values, in order
  std::map<std::pair<std::string, std::string>, std::pair<double, double>> canonical;
  for (const PhiIniCampaign* c : kept) {
    list.push_back({{"id", c->id}, {"phi_ini", c->phi_ini}});
    const Json analysis = analyse_claims(c->rows, options);
    const auto phi0 = phi0_by_curve(*c);
    for (const Json& m : analysis["delta_phi_max"]) {
      const double pressure = m["pressure"].get<double>(), mu = m["mu"].get<double>();
      const auto key = std::make_pair(key_of(pressure), key_of(mu));
      const auto at = canonical.try_emplace(key, pressure, mu).first->second;
      Curve& curve = curves[at];
      curve.pressure = at.first;
      curve.mu = at.second;
      const auto f = phi0.find(key);
      const Phi0 p = f == phi0.end() ? Phi0{} : f->second;
      curve.points.push_back({{"phi_ini", c->phi_ini},
                              {"campaign_id", c->id},
                              {"delta_phi_max", m["delta_phi"]},
                              {"delta_phi_max_se", m["delta_phi_se"]},
                              {"gamma", m["gamma"]},
                              {"seeds", m["seeds"]},
                              {"complete", m["complete"]},
                              {"phi0", num(p.mean)},
                              {"phi0_se", num(p.se)},
                              {"phi0_seeds", p.seeds}});
    }
  }
  Json out_curves = Json::array();
  for (auto& [key, curve] : curves)
    out_curves.push_back({{"pressure", curve.pressure}, {"mu", curve.mu}, {"points", std::move(curve.points)}});
  return {{"campaigns", list}, {"curves", out_curves}};
}

}  // namespace dilatancy::service
