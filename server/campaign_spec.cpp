#include "campaign_spec.hpp"

#include <map>
#include <set>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "engine_json.hpp"
#include "grid_axes.hpp"
#include "object_reader.hpp"
#include "spec_values.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

constexpr long long kMaxCampaignSeeds = 1000;
constexpr std::size_t kMaxParts = 100;

// Re-throws an error of one part's sweep under the part's path ("gamma[2]" → "parts[1].gamma[2]").
[[noreturn]] void rethrow_in_part(const InvalidParameter& e, std::size_t part, bool gamma_from_top) {
  const std::string f = e.field();
  const std::string what = e.what();
  const std::string message = what.substr(what.find(": ") + 2);
  const bool axis = f.rfind("pressure", 0) == 0 || f.rfind("mu", 0) == 0 || f.rfind("gamma", 0) == 0;
  if (!axis || (gamma_from_top && f.rfind("gamma", 0) == 0)) throw InvalidParameter(f, message);
  throw InvalidParameter("parts[" + std::to_string(part) + "]." + f, message);
}

Json value_list(const std::vector<double>& v) {
  Json out = Json::array();
  for (double x : v) out.push_back(x);
  return out;
}

}  // namespace

Json paper_campaign_parts() {
  // 1e-6 … 1 at 3 points a decade, and γ0,eff = 0: the unsheared control of each packing, for
  // reading φ0 as "the area fraction without shear" (the report's phi0=unsheared).
  Json gamma = Json::array({0.0});
  for (double g : axis_values(Json{{"log", {1e-6, 1.0, 19}}}, "gamma", "gamma")) gamma.push_back(g);
  return Json::array(
      {{{"figure", "2, 3"}, {"pressure", {2e-3, 2e-4}}, {"mu", {0, 0.001, 0.01, 0.1, 0.2, 0.4, 1}}, {"gamma", gamma}},
       {{"figure", "4"}, {"pressure", {2e-5, 2e-4, 2e-3}}, {"mu", {1}}, {"gamma", gamma}}});
}

CampaignSpec parse_campaign(const Json& body) {
  const json::ObjectReader b(body, "", {"kind", "name", "preset", "params", "seeds", "parts", "gamma", "priority",
                                        "dry_run", "goal"});
  if (!body.contains("kind")) throw InvalidParameter("kind", "is required: \"paper\" (the only kind so far)");
  if (body["kind"] != "paper")
    throw InvalidParameter("kind", "must be \"paper\" (the only kind so far), got " + body["kind"].dump());

  CampaignSpec c;
  c.name = "reproduce the paper";
  if (b.has("name")) c.name = b.text("name", 200);
  c.priority = static_cast<int>(b.optional_integer("priority", -kMaxPriority, kMaxPriority).value_or(c.priority));
  c.dry_run = b.optional_boolean("dry_run").value_or(c.dry_run);
  // The claims need between-seed errors: 3 seeds unless told otherwise.
  Json seeds = 3;
  if (body.contains("seeds")) {
    const Json& s = body["seeds"];
    if (!s.is_number())
      throw InvalidParameter("seeds", "must be a count k (seeds 1 … k, 1 to " + std::to_string(kMaxCampaignSeeds) +
                                          "), got " + type_name(s));
    integer_at(s, "seeds", 1, kMaxCampaignSeeds);
    seeds = s;
  }
  if (b.has("goal")) {
    c.goal = parse_goal(body["goal"]);
    if (c.goal->delta_phi_error && seeds.get<long long>() < 2)
      throw InvalidParameter("seeds", "a goal with delta_phi_error needs a between-seed error: at least 2 seeds");
  }
  const std::string preset = body.contains("preset") ? (body["preset"].is_string() ? body["preset"].get<std::string>() : "")
                                                     : std::string("paper");
  if (body.contains("preset") && !body["preset"].is_string())
    throw InvalidParameter("preset", "must be the name of a preset, got " + type_name(body["preset"]));

  Json parts = paper_campaign_parts();
  if (body.contains("parts")) {
    parts = body["parts"];
    if (!parts.is_array() || parts.empty() || parts.size() > kMaxParts)
      throw InvalidParameter("parts", "must be a list of 1 to " + std::to_string(kMaxParts) +
                                          " parts {\"figure\", \"pressure\", \"mu\", \"gamma\"}, got " + type_name(parts));
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string at = "parts[" + std::to_string(i) + "]";
      const json::ObjectReader part(parts[i], at, {"figure", "pressure", "mu", "gamma"});
      for (const char* axis : {"pressure", "mu"})
        if (!parts[i].contains(axis)) throw InvalidParameter(at + "." + axis, "is required: a list or an axis");
      if (!parts[i].contains("gamma") && !body.contains("gamma"))
        throw InvalidParameter(at + ".gamma", "is required (or give \"gamma\" for every part)");
      part.optional_text("figure");
    }
  }
  const bool gamma_from_top = body.contains("gamma");

  std::map<std::string, std::size_t> index_of;
  Json resolved_parts = Json::array();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    Json sweep_body = {{"name", c.name}, {"preset", preset}, {"seeds", seeds}};
    if (body.contains("params")) sweep_body["params"] = body["params"];
    sweep_body["pressure"] = parts[i]["pressure"];
    sweep_body["mu"] = parts[i]["mu"];
    sweep_body["gamma"] = gamma_from_top ? body["gamma"] : parts[i]["gamma"];
    SweepSpec part;
    try {
      part = parse_sweep(sweep_body);
    } catch (const InvalidParameter& e) {
      rethrow_in_part(e, i, gamma_from_top);
    }
    std::set<double> pressures, mus, gammas;
    for (NewJob& j : part.jobs) {
      pressures.insert(j.pressure);
      mus.insert(j.mu);
      gammas.insert(j.gamma);
      if (!index_of.try_emplace(j.identity, c.sweep.jobs.size()).second) continue;
      c.sweep.estimated_seconds += j.estimated_s;
      c.sweep.jobs.push_back(std::move(j));
    }
    c.sweep.estimate_measured = c.sweep.estimate_measured && part.estimate_measured;
    if (c.sweep.jobs.size() > kMaxJobsPerSweep)
      throw ApiError(400, "the campaign expands to more than the cap of " + std::to_string(kMaxJobsPerSweep) +
                              " jobs; thin its grid");
    resolved_parts.push_back({{"figure", parts[i].value("figure", "")},
                              {"pressure", value_list({pressures.begin(), pressures.end()})},
                              {"mu", value_list({mus.begin(), mus.end()})},
                              {"gamma", value_list({gammas.begin(), gammas.end()})}});
  }
  c.sweep.name = c.name;
  c.sweep.priority = c.priority;
  c.sweep.goal = c.goal;
  c.sweep.seeds = seed_values(Json{{"seeds", seeds}});

  // The base parameters every job shares (pressure, gamma, mu and seed aside): the fidelity.
  // The parameters as given, a choice's name as its value (valid: parse_sweep read them), so
  // campaigns alike compare alike however they named it.
  Json params = body.value("params", Json::object());
  for (auto& [key, value] : params.items())
    if (value.is_string()) value = static_cast<long long>(param_at(key.c_str(), value, "params." + key));
  Json fidelity = json::to_json(preset_params(preset));
  for (const auto& item : params.items()) fidelity[item.key()] = item.value();
  for (const char* k : kGridAxes) fidelity.erase(k);
  fidelity.erase("seed");
  c.definition = {{"kind", "paper"},
                  {"preset", preset},
                  {"params", params},
                  {"seeds", seeds},
                  {"parts", resolved_parts},
                  {"fidelity", fidelity}};
  return c;
}

}  // namespace dilatancy::service
