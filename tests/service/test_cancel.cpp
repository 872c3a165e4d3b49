// Cancelling a sweep while a real worker runs one of its jobs (server/API.md).
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

class Cancel : public ServiceTest {};

TEST_F(Cancel, CancelStopsTheRunningJobAndTheWorkerMovesOn) {
  // A short lease, so the worker's heartbeat (and with it the stop) comes soon.
  Server& server = start_server({.workers = 0, .lease_s = 3});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "to-cancel"}, {"mu", {0.1, 0.5, 1.0}}, {"preset", "draft"},
                                   {"params", slow_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 3);
  // The worker's runs hold at 30 % until `release` exists: the cancel comes while the first
  // job runs and the other two wait, however fast the engine is. Only the cancel ends that
  // hold; the file is made once it did, for the new work after it.
  const std::string release = dir_ / "release";
  Child& worker = start_worker(server, "w", {}, hold_env(0.3, release));

  Json running;
  ASSERT_TRUE(wait_until([&] {
    const auto jobs = sweep_jobs(api, sweep_id, "running");
    if (jobs.empty() || holds_in(worker.log()) != 1) return false;
    running = jobs[0];
    const Json& p = running["progress"];
    return p.is_object() && finite_number(p.value("fraction", Json())) && p["fraction"].get<double>() >= 0.3;
  }, 120s)) << sweep(api, sweep_id).dump() << "\nworker log:\n" << tail(worker.log(), 20);
  const long long running_id = running["id"];
  EXPECT_LT(running["progress"]["fraction"].get<double>(), 0.9) << "cancelled too late to tell";

  const auto t0 = Clock::now();
  Reply r = api.post("/api/sweeps/" + std::to_string(sweep_id) + "/cancel", Json::object());
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("cancelled", -1), 3) << r.describe();

  Json s = sweep(api, sweep_id);
  EXPECT_EQ(s.value("state", ""), "cancelled") << s.dump();
  EXPECT_EQ(s["counts"].value("queued", -1), 0) << s.dump();
  EXPECT_EQ(s["counts"].value("running", -1), 0) << s.dump();
  EXPECT_EQ(s["counts"].value("cancelled", -1), 3) << s.dump();
  EXPECT_EQ(job(api, running_id).value("state", ""), "cancelled");

  // Nothing failed, so there is nothing to retry.
  r = api.post("/api/sweeps/" + std::to_string(sweep_id) + "/retry", Json::object());
  EXPECT_EQ(r.status, 409) << r.describe();

  // The worker drops the cancelled job at its next heartbeat (its held run ends there) and
  // takes new work.
  const std::string stopped_line = "job " + std::to_string(running_id) + " stopped by the server (cancelled)";
  ASSERT_TRUE(wait_until([&] { return worker.log().find(stopped_line) != std::string::npos; }, 60s))
      << "the worker was not told to stop the cancelled job; log:\n" << tail(worker.log(), 20);
  create_file(release);
  const Json next = submit(api, {{"name", "after-cancel"}, {"preset", "draft"}, {"params", tiny_params()}});
  const long long next_id = next["id"];
  wait_sweep_state(api, next_id, "done", 60s);
  const double took = seconds_since(t0);
  std::printf("[info] new work done %.2f s after the cancel\n", took);
  const auto jobs = sweep_jobs(api, next_id);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].value("worker_id", ""), "w");

  // The cancelled job stays cancelled, and its run was abandoned: no result was stored for it.
  const Json j = job(api, running_id);
  EXPECT_EQ(j.value("state", ""), "cancelled") << j.dump().substr(0, 1000);
  EXPECT_TRUE(j["result"].is_null()) << "the cancelled job's run was delivered anyway";
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 1) << "only the new sweep's result is stored";
  s = sweep(api, sweep_id);
  EXPECT_EQ(s.value("state", ""), "cancelled") << s.dump();
  EXPECT_EQ(s["counts"].value("cancelled", -1), 3) << s.dump();
}

}  // namespace
}  // namespace svc
