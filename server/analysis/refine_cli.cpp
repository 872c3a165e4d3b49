// dilatancy-refine: the adaptive sweeps' planner (refinement.hpp) on a results file, from the
// command line (issue 31, the analysis room): where each curve's γ_c and δφ_max stand, and what
// the next round would run, for a goal given as flags — the same code as a refined sweep's
// GET /api/sweeps/{id}/refinement. Every row of the file is a finished job; the seeds of the
// next points are those the file has.
//
//   dilatancy-refine RESULTS.json [--gamma-resolution R] [--delta-phi-error E] [--z Z]
//                    [--max-seeds K] [--budget-cpu-s B] [--summary]
//
// Prints {"goal", "curves", "plan"}, or with --summary one line per curve and one per decision.
// Exit 0; 2 on a bad flag or an unreadable file; 1 on a row that is not a result.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.hpp"
#include "flag_values.hpp"
#include "goal.hpp"
#include "refinement.hpp"
#include "refinement_json.hpp"
#include "results_file.hpp"

namespace {

namespace cl = dilatancy::command_line;
namespace sv = dilatancy::service;
using Json = nlohmann::json;

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The adaptive sweeps' planner on a results file: each curve's features and the next round.",
               "dilatancy-refine");
  cl::configure(app,
                "dilatancy-refine RESULTS.json [--gamma-resolution R] [--delta-phi-error E] [--z Z] [--max-seeds K] "
                "[--budget-cpu-s B] [--summary]");
  std::string path;
  double resolution = 0, error = 0, budget = 0;
  sv::Goal goal;
  bool summary = false;
  app.add_option("results", path, "a campaign's results.json, or GET /api/results' page")->required();
  cl::add_number(app, "--gamma-resolution", resolution, {.min = sv::kMinGammaResolution, .max = 1000},
                 "locate gamma_c and the peak to within this factor of gamma (none: no gamma inserted)");
  cl::add_number(app, "--delta-phi-error", error, {.min = 0, .max = 1, .min_exclusive = true},
                 "the between-seed standard error every point must reach (none: no seeds added)");
  cl::add_number(app, "--z", goal.z, {.min = 0, .max = 100, .min_exclusive = true},
                 "significance: this many between-seed standard errors");
  cl::add_number(app, "--max-seeds", goal.max_seeds, {.min = 2, .max = sv::kMaxGoalSeeds, .integer = true},
                 "seeds a point may reach");
  cl::add_number(app, "--budget-cpu-s", budget, {.min = 0, .max = 1e12, .min_exclusive = true},
                 "CPU seconds the next round may cost (its jobs at the file's mean CPU time)");
  app.add_flag("--summary", summary, "one line per curve and one per decision");
  try {
    const cl::Parsed parsed = cl::parse(app, argc, argv);
    if (parsed.help) {
      std::fputs(parsed.help_text.c_str(), stdout);
      return 0;
    }
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-refine: %s\n", e.what());
    return 2;
  }
  if (app.count("--gamma-resolution")) goal.gamma_resolution = resolution;
  if (app.count("--delta-phi-error")) goal.delta_phi_error = error;
  if (app.count("--budget-cpu-s")) goal.budget_cpu_s = budget;
  try {
    sv::RefinementInput in;
    in.goal = goal;
    std::set<long long> seeds;
    double cpu = 0;
    int timed = 0;
    for (const sv::FileRow& r : sv::read_results_file(path)) {
      sv::RefinementJob j;
      j.pressure = r.pressure;
      j.mu = r.mu;
      j.gamma = r.gamma;
      j.seed = r.seed;
      j.finished = true;
      const auto& dphi = r.values[DILATANCY_RESULT_FIELD("delta_phi")];
      if (dphi && std::isfinite(*dphi)) j.delta_phi = dphi;
      in.jobs.push_back(j);
      seeds.insert(r.seed);
      if (r.cpu_time_s) {
        cpu += *r.cpu_time_s;
        ++timed;
      }
    }
    in.grid_seeds.assign(seeds.begin(), seeds.end());
    in.cost_per_job_s = timed ? cpu / timed : 0;
    // The budget is the next round's: what the file's jobs cost is spent already, not counted.
    const sv::Plan plan = sv::plan_refinement(in);
    const std::vector<sv::CurveFeatures> curves = sv::locate_features(in.jobs, goal);
    if (summary) {
      for (const sv::CurveFeatures& c : curves) {
        std::cout << "P " << c.pressure << " mu " << c.mu << ": gamma_c ";
        if (c.gamma_c_bracket)
          std::cout << "in [" << c.gamma_c_bracket->first << ", " << c.gamma_c_bracket->second << "]"
                    << (c.gamma_c_resolved ? " (resolved)" : "");
        else
          std::cout << "none (" << c.gamma_c_note << ")";
        std::cout << "; peak " << optional_number(c.peak_gamma).dump() << (c.peak_resolved ? " (resolved)" : "")
                  << "\n";
      }
      std::cout << "next: " << sv::to_string(plan.outcome) << ": " << plan.reason << "\n";
      for (const sv::Decision& d : plan.decisions) std::cout << "  " << d.jobs() << " jobs: " << d.reason << "\n";
      return 0;
    }
    Json out_curves = Json::array();
    for (const sv::CurveFeatures& c : curves) out_curves.push_back(sv::to_json(c));
    const Json out = {{"goal",
                       {{"gamma_resolution", optional_number(goal.gamma_resolution)},
                        {"delta_phi_error", optional_number(goal.delta_phi_error)},
                        {"budget_cpu_s", optional_number(goal.budget_cpu_s)},
                        {"max_seeds", goal.max_seeds},
                        {"z", goal.z}}},
                      {"cost_per_job_s", in.cost_per_job_s},
                      {"curves", out_curves},
                      {"plan", sv::to_json(plan)}};
    std::cout << out.dump(1) << "\n";
    return 0;
  } catch (const sv::UnreadableResults& e) {
    std::fprintf(stderr, "dilatancy-refine: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-refine: results: %s\n", e.what());
    return 1;
  }
}
