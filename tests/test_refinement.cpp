// Sweeps that refine themselves (server/analysis/refinement.hpp, issue 18): the planner run to the end on
// synthetic δφ(γ) curves whose onset of dilatancy and peak are known in closed form, each round's
// jobs "run" by evaluating the curve. No server: the rounds the service plans are these.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>

#include "dilatancy/errors.hpp"
#include "goal_spec.hpp"
#include "refinement.hpp"

namespace dilatancy::service {
namespace {

// A compaction peak of height A at γ_p and the onset of dilatancy at γ_c = 10 γ_p, in
// x = log10 γ: A (1 − (x − x_p)²) on [x_p − 1, x_p + 1], 0 below, −2 A (x − x_c) above.
struct Synthetic {
  double amplitude = 5e-3;
  double gamma_peak = 0.02;
  double noise = 1e-7;  // between-seed scatter (sd); larger where `noisy` says so
  std::function<double(double)> noisy;  // sd as a function of γ, when given
  double gamma_c() const { return 10 * gamma_peak; }
  double mean(double gamma) const {
    const double x = std::log10(gamma), xp = std::log10(gamma_peak), xc = xp + 1;
    if (x < xp - 1) return 0;
    if (x <= xc) return amplitude * (1 - (x - xp) * (x - xp));
    return -2 * amplitude * (x - xc);
  }
  double sample(double gamma, long long seed) const {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 1000003u + static_cast<std::uint64_t>(std::llround(-std::log(gamma) * 1e6)));
    std::normal_distribution<double> normal(0, 1);
    return mean(gamma) + (noisy ? noisy(gamma) : noise) * normal(rng);
  }
};

struct Refined {
  std::vector<RefinementJob> jobs;
  std::vector<Plan> plans;
  double spent = 0;
  int computed = 0;
};

// Plans until the planner stops; every job costs `job_s` CPU seconds.
Refined refine(const Synthetic& s, const std::vector<double>& pressures, const std::vector<double>& grid, const Goal& goal,
           const std::vector<long long>& seeds, double job_s = 1) {
  Refined run;
  const auto add = [&](double pressure, double gamma, long long seed) {
    const double dphi = gamma == 0 ? 0.0 : s.sample(gamma, seed);
    run.jobs.push_back({pressure, 1.0, gamma, seed, true, dphi});
    run.spent += job_s;
    ++run.computed;
  };
  for (double p : pressures)
    for (double g : grid)
      for (long long seed : seeds) add(p, g, seed);
  for (int round = 1; round <= 100; ++round) {
    RefinementInput in;
    in.jobs = run.jobs;
    in.goal = goal;
    in.grid_seeds = seeds;
    in.round = round;
    in.spent_cpu_s = run.spent;
    in.cost_per_job_s = job_s;
    Plan plan = plan_refinement(in);
    run.plans.push_back(plan);
    if (plan.outcome != RefinementOutcome::batch) break;
    for (const Decision& d : plan.decisions) {
      for (long long seed : d.seeds) add(d.pressure, d.gamma, seed);
      for (long long seed : d.control_seeds) add(d.pressure, 0, seed);
    }
  }
  return run;
}

std::vector<double> decades(int from, int to) {
  std::vector<double> out;
  for (int e = from; e <= to; ++e) out.push_back(std::pow(10.0, e));
  return out;
}

std::set<double> gammas_of(const Refined& run) {
  std::set<double> out;
  for (const RefinementJob& j : run.jobs)
    if (j.gamma > 0) out.insert(j.gamma);
  return out;
}

TEST(Refinement, LogMidpointIsGeometricAndShort) {
  EXPECT_DOUBLE_EQ(log_midpoint(1e-3, 1e-2), 0.003162);
  EXPECT_DOUBLE_EQ(log_midpoint(0.1, 1), 0.3162);
  EXPECT_DOUBLE_EQ(log_midpoint(2, 8), 4);
}

// The onset and the peak are located to the resolution, with the jobs bisection needs: the
// onset's decade (0.1, 1) halved in log γ until within 1.26 takes ⌈log2(ln 10 / ln 1.26)⌉ = 4
// points; the peak, a point on each side per round, at most twice that. Against the uniform
// grid that locates both as well (10 points a decade, 61 over 1e-6 … 1), fewer than a third.
TEST(Refinement, LocatesOnsetAndPeakToTheResolutionWithFewJobs) {
  Synthetic s;
  Goal goal;
  goal.gamma_resolution = 1.26;
  const std::vector<long long> seeds{1, 2, 3};
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, seeds);
  ASSERT_FALSE(run.plans.empty());
  EXPECT_EQ(run.plans.back().outcome, RefinementOutcome::goal) << run.plans.back().reason;

  const auto f = locate_features(run.jobs, goal);
  ASSERT_EQ(f.size(), 1u);
  ASSERT_TRUE(f[0].gamma_c_bracket) << f[0].gamma_c_note;
  const auto [lo, hi] = *f[0].gamma_c_bracket;
  EXPECT_LT(lo, s.gamma_c());
  EXPECT_GE(hi, s.gamma_c());
  EXPECT_LE(hi / lo, 1.26);
  EXPECT_TRUE(f[0].gamma_c_resolved);
  ASSERT_TRUE(f[0].peak_gamma) << f[0].peak_note;
  EXPECT_LE(std::abs(std::log(*f[0].peak_gamma / s.gamma_peak)), std::log(1.26));
  EXPECT_TRUE(f[0].peak_resolved);

  const int inserted = static_cast<int>(gammas_of(run).size()) - 7;
  EXPECT_GE(inserted, 4);      // the onset alone needs 4
  EXPECT_LE(inserted, 4 + 8);  // and the peak at most 8 more
  EXPECT_EQ(run.computed, 3 * (7 + inserted));  // the grid's seeds at every point, none added
  const int uniform = 3 * 61;
  EXPECT_LE(3 * run.computed, uniform);
  // Every round's γ lies strictly inside a gap wider than the resolution, named in its reason.
  for (const Plan& p : run.plans)
    for (const Decision& d : p.decisions) {
      EXPECT_EQ(d.kind, DecisionKind::gamma);
      EXPECT_NE(d.reason.find("inserted"), std::string::npos) << d.reason;
      EXPECT_NE(d.reason.find("> 1.26"), std::string::npos) << d.reason;
    }
}

// The reason names the sign change as the issue asks ("δφ changes sign ... beyond 2σ").
TEST(Refinement, TheFirstRoundSaysWhyItInsertsEachPoint) {
  Synthetic s;
  Goal goal;
  goal.gamma_resolution = 1.26;
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, {1, 2, 3});
  ASSERT_GE(run.plans.size(), 2u);
  const Plan& first = run.plans.front();
  ASSERT_EQ(first.outcome, RefinementOutcome::batch);
  ASSERT_FALSE(first.decisions.empty());
  const Decision& onset = first.decisions.front();
  EXPECT_DOUBLE_EQ(onset.gamma, 0.3162);
  EXPECT_NE(onset.reason.find("δφ changes sign beyond 2σ"), std::string::npos) << onset.reason;
  EXPECT_NE(onset.reason.find("between γ = 0.1"), std::string::npos) << onset.reason;
  EXPECT_NE(onset.reason.find("and γ = 1 "), std::string::npos) << onset.reason;
}

// Seeds go where the scatter is: sd 8e-4 around the peak, 1e-5 elsewhere; target 2e-4 (about
// 16 seeds there), at most 30. Points away from the peak keep their 3 seeds.
TEST(Refinement, AddsSeedsOnlyWhereTheErrorIsAboveTheTarget) {
  Synthetic s;
  s.noisy = [](double g) { return g >= 0.005 && g <= 0.15 ? 8e-4 : 1e-5; };
  Goal goal;
  goal.delta_phi_error = 2e-4;
  goal.max_seeds = 30;
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, {1, 2, 3});
  const Plan& last = run.plans.back();
  EXPECT_TRUE(last.outcome == RefinementOutcome::goal || last.outcome == RefinementOutcome::cap) << last.reason;
  std::map<double, std::vector<double>> by_gamma;
  for (const RefinementJob& j : run.jobs) by_gamma[j.gamma].push_back(*j.delta_phi);
  for (const auto& [gamma, values] : by_gamma) {
    if (gamma < 0.005 || gamma > 0.15) {
      EXPECT_EQ(values.size(), 3u) << "γ = " << gamma;
      continue;
    }
    double mean = 0, ss = 0;
    for (double v : values) mean += v / values.size();
    for (double v : values) ss += (v - mean) * (v - mean);
    const double se = std::sqrt(ss / (values.size() - 1) / values.size());
    EXPECT_GT(values.size(), 3u) << "γ = " << gamma;
    EXPECT_TRUE(se <= 2e-4 || values.size() == 30u) << "γ = " << gamma << ": se " << se << " with " << values.size();
  }
  for (const Plan& p : run.plans)
    for (const Decision& d : p.decisions) {
      EXPECT_EQ(d.kind, DecisionKind::seeds);
      EXPECT_NE(d.reason.find("between-seed error"), std::string::npos) << d.reason;
      for (long long seed : d.seeds) EXPECT_GT(seed, 3);
    }
}

// The budget holds: planned only while the estimate fits, and says so when it stops.
TEST(Refinement, StopsAtTheBudgetAndSaysSo) {
  Synthetic s;
  Goal goal;
  goal.gamma_resolution = 1.05;
  goal.budget_cpu_s = 40;
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, {1, 2, 3});
  EXPECT_EQ(run.plans.back().outcome, RefinementOutcome::budget) << run.plans.back().reason;
  EXPECT_NE(run.plans.back().reason.find("budget: "), std::string::npos);
  EXPECT_LE(run.spent, 40);
  EXPECT_GT(run.spent, 40 - 3 * 2);  // stopped only when the next decision did not fit
}

// A curve with unsheared controls: every seed added gets its γ0,eff = 0 run, once.
TEST(Refinement, NewSeedsGetTheirControls) {
  Synthetic s;
  s.noisy = [](double g) { return g >= 0.005 && g <= 0.15 ? 8e-4 : 1e-5; };
  Goal goal;
  goal.delta_phi_error = 2e-4;
  std::vector<double> grid = decades(-6, 0);
  grid.insert(grid.begin(), 0.0);
  const Refined run = refine(s, {2e-4}, grid, goal, {1, 2, 3});
  std::set<long long> sheared, controls;
  std::multiset<long long> control_runs;
  for (const RefinementJob& j : run.jobs) {
    (j.gamma == 0 ? controls : sheared).insert(j.seed);
    if (j.gamma == 0) control_runs.insert(j.seed);
  }
  EXPECT_GT(sheared.size(), 3u);
  EXPECT_EQ(sheared, controls);
  EXPECT_EQ(control_runs.size(), controls.size());  // none twice
}

TEST(Refinement, StopsAfterMaxRounds) {
  Synthetic s;
  Goal goal;
  goal.gamma_resolution = 1.01;
  goal.max_rounds = 2;
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, {1, 2, 3});
  EXPECT_EQ(run.plans.size(), 3u);
  EXPECT_EQ(run.plans.back().outcome, RefinementOutcome::cap);
  EXPECT_NE(run.plans.back().reason.find("max_rounds = 2"), std::string::npos);
}

// No compaction and no onset on the grid: nothing to locate, the goal is met at once.
TEST(Refinement, AFlatCurveNeedsNothing) {
  Synthetic s;
  s.amplitude = 0;
  Goal goal;
  goal.gamma_resolution = 1.26;
  const Refined run = refine(s, {2e-4}, decades(-6, 0), goal, {1, 2, 3});
  ASSERT_EQ(run.plans.size(), 1u);
  EXPECT_EQ(run.plans[0].outcome, RefinementOutcome::goal);
  const auto f = locate_features(run.jobs, goal);
  EXPECT_FALSE(f[0].gamma_c_bracket);
  EXPECT_FALSE(f[0].peak_gamma);
  EXPECT_NE(f[0].peak_note.find("no compaction"), std::string::npos) << f[0].peak_note;
}

// A point whose jobs failed gets new seeds (not the failed ones again).
TEST(Refinement, FailedSeedsAreReplacedByNewOnes) {
  Goal goal;
  goal.gamma_resolution = 2;
  RefinementInput in;
  in.goal = goal;
  in.grid_seeds = {1, 2, 3};
  for (long long seed : {1, 2, 3}) {
    in.jobs.push_back({2e-4, 1, 0.01, seed, true, seed == 1 ? std::optional<double>(1e-3) : std::nullopt});
    in.jobs.push_back({2e-4, 1, 0.1, seed, true, 1e-3 + 1e-6 * seed});
  }
  const Plan plan = plan_refinement(in);
  ASSERT_EQ(plan.outcome, RefinementOutcome::batch) << plan.reason;
  bool found = false;
  for (const Decision& d : plan.decisions)
    if (d.kind == DecisionKind::seeds) {
      found = true;
      EXPECT_EQ(d.gamma, 0.01);
      EXPECT_EQ(d.seeds, (std::vector<long long>{4}));
      EXPECT_NE(d.reason.find("δφ from only 1 of 3 seeds"), std::string::npos) << d.reason;
    }
  EXPECT_TRUE(found);
}

TEST(Goal, BadGoalsAreRefusedNamingTheField) {
  const auto field_of = [](const nlohmann::json& g) {
    try {
      parse_goal(g);
    } catch (const InvalidParameter& e) {
      return e.field() + " | " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(nlohmann::json::object()).rfind("goal |", 0), 0u);
  EXPECT_EQ(field_of({{"delta_phi_error", -1}}).rfind("goal.delta_phi_error |", 0), 0u);
  EXPECT_EQ(field_of({{"delta_phi_error", "small"}}).rfind("goal.delta_phi_error |", 0), 0u);
  EXPECT_EQ(field_of({{"gamma_resolution", 1.0}}).rfind("goal.gamma_resolution |", 0), 0u);
  EXPECT_NE(field_of({{"gamma_resolution", 1.0}}).find("[1.01, 1e+06]"), std::string::npos);
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"budget_cpu_s", 0}}).rfind("goal.budget_cpu_s |", 0), 0u);
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"max_seeds", 1}}).rfind("goal.max_seeds |", 0), 0u);
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"max_rounds", 0}}).rfind("goal.max_rounds |", 0), 0u);
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"z", 0}}).rfind("goal.z |", 0), 0u);
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"resolution", 2}}).rfind("goal.resolution |", 0), 0u);
  EXPECT_EQ(field_of(nlohmann::json::array()).rfind("goal", 0), 0u);
  EXPECT_EQ(field_of({{"delta_phi_error", 2e-4}, {"gamma_resolution", 1.26}, {"budget_cpu_s", 2e4}}), "accepted");
  // null is "not set" (a client's None), as leaving the key out.
  EXPECT_EQ(field_of({{"gamma_resolution", 2}, {"budget_cpu_s", nullptr}, {"z", nullptr}}), "accepted");
  EXPECT_FALSE(parse_goal({{"gamma_resolution", 2}, {"budget_cpu_s", nullptr}}).budget_cpu_s);
  EXPECT_EQ(field_of({{"delta_phi_error", nullptr}, {"gamma_resolution", nullptr}}).rfind("goal |", 0), 0u);
}

}  // namespace
}  // namespace dilatancy::service
