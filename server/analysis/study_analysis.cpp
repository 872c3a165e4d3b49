#include "study_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "dilatancy/cost_model.hpp"
#include "engine_json.hpp"
#include "grid_axes.hpp"
#include "study_knobs.hpp"

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

Json number_or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? Json(*v) : Json(nullptr);
}

struct Point {
  int reference = 0;
  std::string knob, preset;
  std::optional<double> value;
  int jobs = 0, done = 0;
  std::vector<double> delta_phi, delta_phi_err;  // of the done jobs with a finite δφ
  double cpu_s = 0, wall_s = 0;
  bool cpu_known = true;
  // Filled by the analysis:
  std::optional<double> mean, se;
};

// δφ of a point: the mean over its runs; its standard error: between the runs when there are
// several (seeds), else the run's own error (from the scatter of its measured cycles).
void summarise(Point& p) {
  const std::size_t n = p.delta_phi.size();
  if (n == 0) return;
  double sum = 0;
  for (double x : p.delta_phi) sum += x;
  const double mean = sum / static_cast<double>(n);
  p.mean = mean;
  if (n == 1) {
    if (std::isfinite(p.delta_phi_err[0])) p.se = p.delta_phi_err[0];
    return;
  }
  double ss = 0;
  for (double x : p.delta_phi) ss += (x - mean) * (x - mean);
  p.se = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Where the reference itself lacks a δφ the error is unknown (null), not zero.
struct Comparison {
  Json error = nullptr, combined_se = nullptr, z = nullptr, significant = nullptr;
};

Comparison compare(const Point& p, const Point* ref) {
  Comparison c;
  if (!ref || !p.mean || !ref->mean) return c;
  const double error = std::abs(*p.mean - *ref->mean);
  c.error = error;
  if (p.se && ref->se) {
    const double combined = std::sqrt(*p.se * *p.se + *ref->se * *ref->se);
    c.combined_se = combined;
    if (combined > 0) {
      c.z = error / combined;
      c.significant = error > kSignificantZ * combined;
    }
  }
  return c;
}

std::string csv_field(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());
  return buf;
}

}  // namespace

Json analyse_study(const std::vector<StudyRow>& rows, const Json& study) {
  // Points in the rows' order: (reference, knob, value, preset).
  using Key = std::tuple<int, std::string, double, std::string>;
  std::map<Key, Point> points;
  std::map<int, Json> references;
  std::map<std::int64_t, const StudyRow*> distinct_jobs;
  for (const StudyRow& r : rows) {
    const Key key{r.reference, r.knob, r.value.value_or(0.0), r.preset};
    Point& p = points[key];
    p.reference = r.reference;
    p.knob = r.knob;
    p.value = r.value;
    p.preset = r.preset;
    ++p.jobs;
    if (r.state == JobState::done) {
      ++p.done;
      if (r.delta_phi && std::isfinite(*r.delta_phi)) {
        p.delta_phi.push_back(*r.delta_phi);
        p.delta_phi_err.push_back(r.delta_phi_err.value_or(NAN));
      }
      if (r.cpu_time_s)
        p.cpu_s += *r.cpu_time_s;
      else
        p.cpu_known = false;
      p.wall_s += r.wall_time_s.value_or(0.0);
    }
    references.try_emplace(r.reference,
                           Json{{"index", r.reference}, {"pressure", r.pressure}, {"gamma", r.gamma}, {"mu", r.mu}});
    distinct_jobs.try_emplace(r.job_id, &r);
  }
  for (auto& [key, p] : points) summarise(p);

  // The reference of each knob's errors is the knob's accurate end at the same reference
  // point, every other parameter at the base: the one-at-a-time design makes it the only run
  // that differs from the knob's other settings in that knob alone, so the distance measures
  // what that knob costs in accuracy. (The study's single most accurate run, its reference
  // preset, differs from them in every knob at once; it is the reference of the presets.)
  std::map<std::pair<int, std::string>, const Point*> accurate_end;
  for (const auto& [key, p] : points) {
    if (p.knob == "preset") continue;
    const StudyKnob* knob = find_study_knob(p.knob);
    const bool smallest = knob && knob->accurate_is_smallest;
    const Point*& best = accurate_end[{p.reference, p.knob}];
    if (!best || (smallest ? *p.value < *best->value : *p.value > *best->value)) best = &p;
  }
  const std::optional<std::string> reference_preset = study_reference_preset(study);
  std::map<int, const Point*> preset_reference;
  for (const auto& [key, p] : points)
    if (p.knob == "preset" && reference_preset && p.preset == *reference_preset) preset_reference[p.reference] = &p;

  Json out_points = Json::array();
  // Per preset: its points, for the presets' summary.
  std::map<std::string, std::vector<std::pair<const Point*, Comparison>>> by_preset;
  std::vector<std::string> preset_order;
  for (const auto& [key, p] : points) {
    const bool is_preset = p.knob == "preset";
    const Point* ref = nullptr;
    if (is_preset) {
      const auto it = preset_reference.find(p.reference);
      ref = it == preset_reference.end() ? nullptr : it->second;
    } else {
      ref = accurate_end.at({p.reference, p.knob});
    }
    const bool is_reference = ref == &p;
    const Comparison c = is_reference ? Comparison{} : compare(p, ref);
    if (is_preset) {
      if (!by_preset.count(p.preset)) preset_order.push_back(p.preset);
      by_preset[p.preset].push_back({&p, c});
    }
    out_points.push_back({{"reference", p.reference},
                          {"knob", p.knob},
                          {"value", number_or_null(p.value)},
                          {"preset", is_preset ? Json(p.preset) : Json(nullptr)},
                          {"jobs", p.jobs},
                          {"done", p.done},
                          {"delta_phi", number_or_null(p.mean)},
                          {"delta_phi_se", number_or_null(p.se)},
                          {"runs", p.delta_phi.size()},
                          {"cpu_s", p.done > 0 && p.cpu_known ? Json(p.cpu_s) : Json(nullptr)},
                          {"wall_s", p.done > 0 ? Json(p.wall_s) : Json(nullptr)},
                          {"is_reference", is_reference},
                          {"reference_delta_phi", ref ? number_or_null(ref->mean) : Json(nullptr)},
                          {"reference_delta_phi_se", ref ? number_or_null(ref->se) : Json(nullptr)},
                          {"error", c.error},
                          {"combined_se", c.combined_se},
                          {"z", c.z},
                          {"significant", c.significant}});
  }

  // A preset's cost: its CPU (and wall) seconds per job, the mean over the reference points;
  // its error: the largest over the reference points of |δφ − δφ of the reference preset|,
  // with the combined standard error of that comparison. The reference preset has no more
  // accurate run to be compared with: its figure is the largest standard error of its δφ.
  Json presets = Json::array();
  for (const std::string& name : preset_order) {
    double cpu = 0, wall = 0;
    int done = 0;
    bool cpu_known = true;
    std::optional<double> worst, worst_se, worst_own_se;
    bool any_significant = false;
    int compared = 0;
    for (const auto& [p, c] : by_preset[name]) {
      done += p->done;
      cpu += p->cpu_s;
      wall += p->wall_s;
      cpu_known = cpu_known && p->cpu_known;
      if (p->se && (!worst_own_se || *p->se > *worst_own_se)) worst_own_se = p->se;
      if (c.error.is_null()) continue;
      ++compared;
      if (!worst || c.error.get<double>() > *worst) {
        worst = c.error.get<double>();
        worst_se = c.combined_se.is_null() ? std::nullopt : std::optional<double>(c.combined_se.get<double>());
      }
      any_significant = any_significant || (c.significant.is_boolean() && c.significant.get<bool>());
    }
    const bool is_reference = reference_preset && name == *reference_preset;
    presets.push_back({{"name", name},
                       {"is_reference", is_reference},
                       {"jobs_done", done},
                       {"cpu_s_per_job", done > 0 && cpu_known ? Json(cpu / done) : Json(nullptr)},
                       {"wall_s_per_job", done > 0 ? Json(wall / done) : Json(nullptr)},
                       {"error", number_or_null(worst)},
                       {"combined_se", number_or_null(worst_se)},
                       {"references_compared", compared},
                       {"significant", compared > 0 ? Json(any_significant) : Json(nullptr)},
                       {"max_delta_phi_se", number_or_null(worst_own_se)}});
  }

  // The cost model's calibration: CPU ns per estimated particle-step, the median over the
  // study's distinct computed jobs, with and without friction.
  // Also the cost-weighted figure, Σ CPU / Σ particle-steps: the one that gets a sweep's total
  // (and a big job's) right, where the median follows the many small jobs.
  std::vector<double> frictional, frictionless;
  double cpu_sum[2] = {0, 0}, steps_sum[2] = {0, 0};
  int total = 0, finished = 0;
  for (const auto& [id, r] : distinct_jobs) {
    ++total;
    if (is_final(r->state)) ++finished;
    if (r->state != JobState::done || !r->cpu_time_s) continue;
    const ProtocolParams params = json::protocol_params_from_json(Json::parse(r->params_json));
    const double particle_steps = model_cost(params).particle_steps;
    (params.mu > 0 ? frictional : frictionless).push_back(*r->cpu_time_s / particle_steps * 1e9);
    cpu_sum[params.mu > 0] += *r->cpu_time_s;
    steps_sum[params.mu > 0] += particle_steps;
  }
  const auto fit = [&](const std::vector<double>& v, int k) {
    return v.empty() ? Json(nullptr)
                     : Json{{"ns_per_particle_step", median(v)},
                            {"weighted_ns_per_particle_step", cpu_sum[k] / steps_sum[k] * 1e9},
                            {"jobs", v.size()}};
  };

  Json refs = Json::array();
  for (auto& [i, r] : references) refs.push_back(r);
  return {{"references", refs},
          {"jobs", total},
          {"jobs_finished", finished},
          {"complete", total > 0 && finished == total},
          {"significant_z", kSignificantZ},
          {"reference_preset", reference_preset ? Json(*reference_preset) : Json(nullptr)},
          {"points", out_points},
          {"presets", presets},
          {"calibration", {{"frictional", fit(frictional, 1)}, {"frictionless", fit(frictionless, 0)}}}};
}

std::string study_csv(const Json& analysis) {
  static const char* const columns[] = {
      "reference", "pressure", "gamma",        "mu",    "knob",        "value", "preset",
      "jobs",      "done",     "delta_phi",    "delta_phi_se", "cpu_s", "wall_s",
      "is_reference", "error", "combined_se",  "z",     "significant"};
  // Appended piecewise: "," + text trips a false -Wrestrict in GCC 12.
  std::string out;
  for (const char* c : columns) {
    if (!out.empty()) out += ',';
    out += c;
  }
  out += '\n';
  std::map<long long, Json> refs;
  for (const Json& r : analysis["references"]) refs[r["index"].get<long long>()] = r;
  for (const Json& p : analysis["points"]) {
    const Json& ref = refs[p["reference"].get<long long>()];
    std::string line;
    for (const char* c : columns) {
      const std::string key = c;
      const Json& v = is_grid_axis(key) ? ref[key] : p[key];
      if (!line.empty()) line += ',';
      line += csv_field(v);
    }
    out += line;
    out += '\n';
  }
  return out;
}

}  // namespace dilatancy::service
