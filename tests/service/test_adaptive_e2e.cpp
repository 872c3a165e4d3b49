// Adaptive sweeps through the real server and real workers (issue 18, API.md "Adaptive
// sweeps"): a sweep with a goal refines itself round by round until the goal or the budget,
// a killed server resumes its refinement without planning a round twice, and bad goals are
// refused naming the field.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "harness.hpp"

namespace svc {
namespace {

class Adaptive : public ServiceTest {};

// P̂ = 2e-3, μ = 1: the draft engine's tiny jobs (~0.05 s) over γ0,eff 1e-3 … 1 and the
// unsheared controls, 3 seeds.
Json adaptive_body(const Json& goal) {
  return {{"name", "adaptive"},
          {"preset", "draft"},
          {"params", tiny_params()},
          {"pressure", {2e-3}},
          {"mu", {1}},
          {"gamma", {0, 1e-3, 1e-2, 0.1, 1}},
          {"seeds", 3},
          {"goal", goal}};
}

Json refinement(Api& api, long long id) { return api.get_ok("/api/sweeps/" + std::to_string(id) + "/refinement"); }

Json wait_stopped(Api& api, long long id, std::chrono::milliseconds timeout) {
  Json r;
  const bool stopped = wait_until(
      [&] {
        r = refinement(api, id);
        return r.value("state", "") == "stopped";
      },
      timeout, 200ms);
  if (!stopped) throw std::runtime_error("the refinement did not stop in time: " + r.dump().substr(0, 2000));
  return r;
}

// What every refinement must be, however it ended: rounds 0 … R in order, each batch's jobs
// the sum of its decisions', every job of the sweep planned by exactly one round, no point
// run twice, and every inserted γ strictly inside a gap of the points before its round.
void expect_consistent(Api& api, long long id, const Json& r) {
  const auto jobs = sweep_jobs(api, id);
  const Json& rounds = r.at("rounds");
  ASSERT_FALSE(rounds.empty());
  // (P̂, μ) → its γ > 0 before round k: all of them less those inserted at round k or later.
  std::map<std::pair<double, double>, std::set<double>> known;
  for (const auto& j : jobs)
    if (j.at("gamma").get<double>() > 0)
      known[{j.at("pressure").get<double>(), j.at("mu").get<double>()}].insert(j.at("gamma").get<double>());
  for (const auto& round : rounds)
    for (const auto& d : round.at("decisions"))
      if (d.at("kind") == "gamma") known[{d.at("pressure").get<double>(), d.at("mu").get<double>()}].erase(d.at("gamma").get<double>());
  int total = 0;
  std::set<std::tuple<double, double, double>> inserted;
  for (std::size_t k = 0; k < rounds.size(); ++k) {
    const Json& round = rounds[k];
    EXPECT_EQ(round.at("round").get<int>(), static_cast<int>(k));
    total += round.at("jobs").get<int>();
    const bool last = k + 1 == rounds.size();
    EXPECT_EQ(round.at("outcome").get<std::string>() == "batch", !last) << round.dump();
    if (k == 0) {
      EXPECT_EQ(round.at("decisions").size(), 1u);
      EXPECT_EQ(round.at("decisions")[0].at("kind"), "grid");
      continue;
    }
    int decided = 0;
    const auto before = known;
    for (const auto& d : round.at("decisions")) {
      decided += d.at("jobs").get<int>();
      EXPECT_FALSE(d.at("reason").get<std::string>().empty());
      if (d.at("kind") != "gamma") continue;
      const double p = d.at("pressure").get<double>(), mu = d.at("mu").get<double>(), g = d.at("gamma").get<double>();
      EXPECT_TRUE(inserted.insert({p, mu, g}).second) << "γ = " << g << " inserted twice";
      const auto& gs = before.at({p, mu});
      EXPECT_FALSE(gs.count(g)) << "γ = " << g << " was there before round " << k;
      const auto above = gs.upper_bound(g);
      EXPECT_TRUE(above != gs.end() && above != gs.begin()) << "γ = " << g << " outside the grid";
      EXPECT_NE(d.at("reason").get<std::string>().find("inserted"), std::string::npos) << d.dump();
      known[{p, mu}].insert(g);
    }
    EXPECT_EQ(round.at("jobs").get<int>(), decided) << round.dump();
  }
  EXPECT_EQ(total, static_cast<int>(jobs.size()));
  std::set<std::tuple<double, double, double, long long>> points;
  for (const auto& j : jobs)
    EXPECT_TRUE(points.insert({j.at("pressure").get<double>(), j.at("mu").get<double>(), j.at("gamma").get<double>(),
                               j.at("seed").get<long long>()})
                    .second)
        << "a point run twice: " << j.dump();
}

TEST_F(Adaptive, RefinesUntilItsGoalThroughServerAndWorkers) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();
  const Json goal = {{"gamma_resolution", 1.5}, {"delta_phi_error", 2e-3}, {"max_seeds", 6}, {"max_rounds", 12}};
  const Json answer = submit(api, adaptive_body(goal));
  const long long id = answer.at("id").get<long long>();
  EXPECT_EQ(answer.at("jobs").get<int>(), 15);

  const Json r = wait_stopped(api, id, 180s);
  SCOPED_TRACE(r.dump().substr(0, 4000));
  const std::string outcome = r.at("outcome");
  EXPECT_TRUE(outcome == "goal" || outcome == "cap") << outcome;
  EXPECT_GE(r.at("round").get<int>(), 1);
  EXPECT_EQ(r.at("goal").at("gamma_resolution").get<double>(), 1.5);
  expect_consistent(api, id, r);
  const Json s = sweep(api, id);
  EXPECT_EQ(s.at("state"), "done");
  EXPECT_EQ(s.at("refinement").at("state"), "stopped");
  EXPECT_EQ(s.at("refinement").at("round"), r.at("round"));
  EXPECT_GT(s.at("total").get<int>(), 15);  // it did refine

  ASSERT_EQ(r.at("curves").size(), 1u);
  const Json& curve = r.at("curves")[0];
  if (outcome == "goal" && curve.at("gamma_c_bracket").is_array()) {
    const double lo = curve["gamma_c_bracket"][0], hi = curve["gamma_c_bracket"][1];
    EXPECT_LE(hi / lo, 1.5);
    EXPECT_TRUE(curve.at("gamma_c_resolved").get<bool>());
  }
  // Every refined point is a stored result like any other, the controls of new seeds too.
  std::set<long long> sheared_seeds, control_seeds;
  for (const auto& row : results(api, "sweep=" + std::to_string(id)))
    (row.at("gamma").get<double>() == 0 ? control_seeds : sheared_seeds).insert(row.at("seed").get<long long>());
  EXPECT_EQ(sheared_seeds, control_seeds);
}

TEST_F(Adaptive, StopsAtItsBudget) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();
  // The budget: 60 jobs' worth, at least 4 CPU s. The first batch (15 jobs) runs whatever it
  // costs, so a fixed budget would be overrun on a machine a few times slower than the
  // development box. One job like the sweep's measures the cost (another μ: not a point of
  // the sweep, whose results it would otherwise lend).
  const long long probe = submit(api, {{"name", "cost"}, {"preset", "draft"}, {"params", tiny_params()},
                                       {"pressure", {2e-3}}, {"mu", {0.5}}, {"gamma", {0.1}}})
                              .at("id")
                              .get<long long>();
  wait_sweep_state(api, probe, "done", 120s);
  const double job_cpu_s = job(api, sweep_jobs(api, probe).at(0).at("id").get<long long>())["provenance"].at("cpu_time_s");
  const double budget = std::max(4.0, 60 * job_cpu_s);
  std::printf("[info] a job costs %.3f CPU s; the budget is %.2f CPU s\n", job_cpu_s, budget);
  // An error it cannot reach within the budget: δφ scatters by ~1e-3 between seeds, so 1e-6
  // asks for ~10⁶ seeds a point, and every round doubles them.
  const Json goal = {{"delta_phi_error", 1e-6}, {"max_seeds", 1000}, {"budget_cpu_s", budget}};
  const long long id = submit(api, adaptive_body(goal)).at("id").get<long long>();
  const Json r = wait_stopped(api, id, 180s);
  SCOPED_TRACE(r.dump().substr(0, 4000));
  EXPECT_EQ(r.at("outcome"), "budget");
  EXPECT_EQ(r.at("reason").get<std::string>().rfind("budget: ", 0), 0u);
  expect_consistent(api, id, r);
  // The CPU seconds its results took, summed here from its jobs: within the budget.
  double spent = 0;
  for (const auto& j : sweep_jobs(api, id, "done")) {
    const Json detail = job(api, j.at("id").get<long long>());
    const Json& p = detail.at("provenance");
    if (p.at("computed_by_job") == j.at("id")) spent += p.at("cpu_time_s").get<double>();
  }
  EXPECT_GT(spent, budget / 2);  // it did spend most of it
  EXPECT_LE(spent, budget);
  EXPECT_NEAR(r.at("spent_cpu_s").get<double>(), spent, 1e-6);
}

// The server SIGKILLed while refining (a standalone worker keeps running), restarted on the
// same database and port: the refinement ends, and no round, γ or job is there twice.
TEST_F(Adaptive, ServerKilledMidRefinementResumesWithoutDuplicates) {
  ServerOptions options{.workers = 0, .lease_s = 2, .port = free_port()};
  Server& first = start_server(options);
  Api& api1 = first.api();
  const Json goal = {{"gamma_resolution", 1.2}, {"max_rounds", 8}};
  const long long id = submit(api1, adaptive_body(goal)).at("id").get<long long>();
  // The worker's runs hold half-way while `release` is absent, and the test lets them go on
  // one at a time until round 2 is planned: the kill then comes with a job of that round held,
  // so mid-refinement (a round is planned only once none of its sweep's jobs is left), however
  // fast the engine is. No checkpoints: the hold would write one; this test is not about them.
  const std::string release = dir_ / "release";
  Child& worker = start_worker(first, "w1", {"--checkpoint-every-s", "0"}, hold_env(0.5, release));
  Json at_kill;
  ASSERT_TRUE(wait_until([&] {
    const std::string log = worker.log();
    if (holds_in(log) == releases_in(log)) return false;  // no run held right now
    at_kill = refinement(api1, id);
    if (at_kill.at("round").get<int>() >= 2) return true;
    // This run goes on (and, if the next one comes quickly, that one too), the next holds.
    const std::size_t released = releases_in(log) + 1;
    create_file(release);
    wait_until([&] { return releases_in(worker.log()) >= released; }, 60s, 5ms);
    std::filesystem::remove(release);
    return false;
  }, 300s, 20ms)) << "round 2 was not planned; " << refinement(api1, id).dump().substr(0, 2000)
                  << "\nworker log:\n" << tail(worker.log(), 20);
  ASSERT_EQ(at_kill.value("state", ""), "refining") << at_kill.dump().substr(0, 2000);
  first.proc().signal(SIGKILL);
  first.proc().kill_and_reap();
  create_file(release);  // from here on the worker's runs go on unheld

  Server& second = start_server(options);
  Api& api2 = second.api();
  const Json r = wait_stopped(api2, id, 180s);
  SCOPED_TRACE(r.dump().substr(0, 4000));
  EXPECT_NE(r.at("outcome"), "cancelled");
  expect_consistent(api2, id, r);
  worker.signal(SIGTERM);
}

TEST_F(Adaptive, BadGoalsAreRefusedNamingTheFieldAndCreateNothing) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const auto refused = [&](const Json& body, const std::string& field, const std::string& path = "/api/sweeps") {
    const Reply reply = api.post(path, body);
    EXPECT_EQ(reply.status, 400) << reply.describe();
    EXPECT_EQ(reply.json.value("field", ""), field) << reply.describe();
  };
  refused(adaptive_body({{"gamma_resolution", 0.5}}), "goal.gamma_resolution");
  refused(adaptive_body({{"delta_phi_error", -1e-4}}), "goal.delta_phi_error");
  refused(adaptive_body({{"gamma_resolution", 2}, {"budget_cpu_s", "lots"}}), "goal.budget_cpu_s");
  refused(adaptive_body({{"gamma_resolution", 2}, {"max_seeds", 0}}), "goal.max_seeds");
  refused(adaptive_body({{"gamma_resolution", 2}, {"tolerance", 1}}), "goal.tolerance");
  refused(adaptive_body(Json::object()), "goal");
  refused(adaptive_body({{"gamma_resolution", 2}, {"budget_cpu_s", 1e-3}}), "goal.budget_cpu_s");
  Json one_seed = adaptive_body({{"delta_phi_error", 1e-4}});
  one_seed["seeds"] = 1;
  refused(one_seed, "seeds");
  Json one_gamma = adaptive_body({{"gamma_resolution", 2}});
  one_gamma["gamma"] = {0, 0.01};
  refused(one_gamma, "gamma");
  refused({{"kind", "paper"}, {"preset", "draft"}, {"goal", {{"z", -2}, {"gamma_resolution", 2}}}}, "goal.z",
          "/api/campaigns");
  EXPECT_TRUE(api.get_ok("/api/sweeps").at("sweeps").empty());
  // A sweep without a goal has no refinement.
  const long long plain = submit(api, {{"name", "plain"}, {"preset", "draft"}, {"params", tiny_params()}}).at("id");
  EXPECT_EQ(api.get("/api/sweeps/" + std::to_string(plain) + "/refinement").status, 404);
  EXPECT_FALSE(sweep(api, plain).contains("refinement"));
}

}  // namespace
}  // namespace svc
