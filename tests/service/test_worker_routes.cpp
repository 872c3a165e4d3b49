// The worker routes driven directly by the test (no engine runs): many concurrent claimers,
// and the claim/heartbeat/failure/release/result contract of server/API.md.
#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"

namespace svc {
namespace {

Json engine_of(Api& api) { return api.get_ok("/api/health").at("engine"); }

// A well-formed engine result (the shape of dilatancy::json::to_json(ProtocolResult)).
Json fake_result(const Json& params, const Json& engine, double delta_phi) {
  return {{"kind", "protocol"},
          {"delta_phi", delta_phi},
          {"delta_phi_err", 1e-5},
          {"phi0", 0.81},
          {"storage_modulus", 0.01},
          {"loss_modulus", 0.002},
          {"params", params},
          {"engine", engine},
          {"effects", "cundall_strack+walls+pressure+oscillation"},
          {"l0", 7.0},
          {"steps", 1000},
          {"wall_disks", 7},
          {"wall_time_s", 0.001},
          {"phi_cycles", {0.81, 0.81 + delta_phi}},
          {"transient_phi_cycles", {0.81}},
          {"relaxation",
           {{"converged", true}, {"kinetic_energy", 1e-10}, {"phi0", 0.81}, {"pressure_bottom", 2e-3},
            {"pressure_top", 2e-3}, {"steps", 100}}},
          {"series",
           {{"time", {0.0}}, {"strain", {0.0}}, {"phi", {0.81}}, {"shear_stress", {0.0}},
            {"pressure_bottom", {2e-3}}, {"pressure_top", {2e-3}}, {"coordination", {4.0}},
            {"kinetic_energy", {0.0}}, {"sliding_fraction", {0.0}}}}};
}

Json provenance(const Json& engine) {
  return {{"host", "test-host"},
          {"started_at", at_time(1.7e9)},      // `_at`: Unix seconds (API.md)
          {"finished_at", at_time(1.7e9 + 1)},
          {"wall_time_s", 1.0},
          {"engine", engine}};
}

Json claim_body(const std::string& worker, const std::string& version) {
  return {{"worker_id", worker}, {"host", "test-host"}, {"engine_version", version}};
}

std::string job_path(long long id, const std::string& what) {
  return "/api/worker/jobs/" + std::to_string(id) + "/" + what;
}

class WorkerRoutes : public ServiceTest {};

// Test 9: 8 threads claim and report 200 jobs at once; each job is handed out once.
TEST_F(WorkerRoutes, ConcurrentClaimsHandOutEachJobOnce) {
  Server& server = start_server({.workers = 0, .lease_s = 30});
  Api& api = server.api();
  const Json engine = engine_of(api);
  const std::string version = engine.at("version");
  const Json answer = submit(api, {{"name", "concurrent"},
                                   {"gamma", {{"linear", {0.001, 0.2, 50}}}},
                                   {"mu", {0.1, 0.2, 0.5, 1.0}},
                                   {"preset", "draft"},
                                   {"params", tiny_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 200) << answer.dump();

  // A worker of another engine version gets nothing.
  const Reply other = api.post("/api/worker/claim", claim_body("stranger", version + "-other"));
  EXPECT_EQ(other.status, 409) << other.describe();

  constexpr int kThreads = 8;
  std::mutex mu;
  std::vector<std::string> errors;
  std::map<long long, std::vector<std::string>> claimed_by;  // job id -> workers
  std::map<long long, double> reported;                      // job id -> delta_phi sent
  const auto fail = [&](const std::string& e) {
    std::lock_guard lock(mu);
    errors.push_back(e);
  };
  std::vector<std::thread> threads;
  const auto t0 = Clock::now();
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Api mine(server.port());
      const std::string worker = "thread-" + std::to_string(t);
      for (int k = 0; k < 400; ++k) {  // bounded: 200 jobs in all
        const Reply c = mine.post("/api/worker/claim", claim_body(worker, version));
        if (c.status == 204) return;
        if (c.status != 200 || !c.is_json()) return fail(worker + " claim: " + c.describe());
        const Json& j = c.json.at("job");
        const long long id = j.at("id");
        const Json attempt = j.at("attempt");
        const double delta_phi = 1e-4 * static_cast<double>(id);
        {
          std::lock_guard lock(mu);
          claimed_by[id].push_back(worker);
          reported[id] = delta_phi;
        }
        const Reply hb = mine.post(job_path(id, "heartbeat"),
                                   {{"worker_id", worker}, {"attempt", attempt},
                                    {"progress", {{"phase", "shear"}, {"cycle", 1}, {"cycles_total", 3},
                                                  {"fraction", 0.5}, {"phi", 0.81}}}});
        if (hb.status != 200 || !hb.is_json() || hb.json.value("continue", false) != true)
          fail(worker + " heartbeat of job " + std::to_string(id) + ": " + hb.describe());
        const Reply res = mine.post(job_path(id, "result"),
                                    {{"worker_id", worker}, {"attempt", attempt},
                                     {"result", fake_result(j.at("params"), engine, delta_phi)},
                                     {"provenance", provenance(engine)}});
        if (res.status != 200 || !res.is_json() || res.json.value("stored", false) != true ||
            res.json.value("duplicate", true) != false)
          fail(worker + " result of job " + std::to_string(id) + ": " + res.describe());
      }
      fail(worker + ": more claims than jobs");
    });
  }
  for (auto& th : threads) th.join();
  std::printf("[info] 200 claims + heartbeats + results from %d threads in %.2f s\n", kThreads, seconds_since(t0));
  for (const auto& e : errors) ADD_FAILURE() << e;

  EXPECT_EQ(claimed_by.size(), 200u);
  for (const auto& [id, workers] : claimed_by)
    EXPECT_EQ(workers.size(), 1u) << "job " << id << " handed out " << workers.size() << " times";
  std::set<long long> sweep_ids;
  for (const auto& j : sweep_jobs(api, sweep_id)) {
    sweep_ids.insert(j["id"].get<long long>());
    EXPECT_EQ(j.value("state", ""), "done") << j.dump();
    EXPECT_EQ(j.value("attempts", -1), 1) << j.dump();
    const auto it = claimed_by.find(j["id"].get<long long>());
    if (it != claimed_by.end()) {
      EXPECT_EQ(j.value("worker_id", ""), it->second.front()) << j.dump();
    }
  }
  EXPECT_EQ(sweep_ids.size(), 200u);
  for (const auto& [id, w] : claimed_by) EXPECT_TRUE(sweep_ids.count(id)) << "claimed job " << id << " is not in the sweep";

  const Json s = sweep(api, sweep_id);
  EXPECT_EQ(s.value("state", ""), "done") << s.dump();
  EXPECT_EQ(s["counts"].value("done", -1), 200) << s.dump();
  const auto rows = results(api, "sweep=" + std::to_string(sweep_id));
  EXPECT_EQ(rows.size(), 200u);
  std::set<long long> row_jobs;
  for (const auto& r : rows) {
    const long long id = r["job_id"];
    row_jobs.insert(id);
    ASSERT_TRUE(reported.count(id)) << r.dump();
    EXPECT_NEAR(r["delta_phi"].get<double>(), reported[id], 1e-9 * reported[id]) << r.dump();
  }
  EXPECT_EQ(row_jobs.size(), 200u);
  EXPECT_EQ(api.get_ok("/api/results?limit=10").value("total", -1), 200);
  EXPECT_EQ(api.post("/api/worker/claim", claim_body("late", version)).status, 204);
}

// Claim, heartbeat, lease lost, retryable and final failures, release, retry, result.
TEST_F(WorkerRoutes, ClaimHeartbeatFailureReleaseRetryResult) {
  Server& server = start_server({.workers = 0, .lease_s = 30});
  Api& api = server.api();
  const Json engine = engine_of(api);
  const std::string version = engine.at("version");
  const long long sweep_id = submit(api, {{"name", "routes"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  const auto claim = [&](const std::string& w) { return api.post("/api/worker/claim", claim_body(w, version)); };
  const auto hb = [&](long long id, const std::string& w, const Json& attempt) {
    return api.post(job_path(id, "heartbeat"),
                    {{"worker_id", w}, {"attempt", attempt},
                     {"progress", {{"phase", "shear"}, {"cycle", 1}, {"cycles_total", 4}, {"fraction", 0.25},
                                   {"phi", 0.8}}}});
  };

  Reply c = claim("A");
  ASSERT_EQ(c.status, 200) << c.describe();
  const long long id = c.json["job"]["id"];
  const Json a1 = c.json["job"]["attempt"];
  EXPECT_EQ(a1, 1) << c.describe();
  EXPECT_TRUE(c.json["job"]["params"].is_object()) << c.describe();
  EXPECT_EQ(c.json["job"]["params"].value("n", -1), 64) << c.describe();
  ASSERT_TRUE(finite_number(c.json.value("lease_s", Json())) && finite_number(c.json.value("heartbeat_s", Json())))
      << c.describe();
  EXPECT_DOUBLE_EQ(c.json["lease_s"].get<double>(), 30.0);
  EXPECT_GT(c.json["heartbeat_s"].get<double>(), 0.0);
  EXPECT_LT(c.json["heartbeat_s"].get<double>(), 30.0);

  Json j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "running") << j.dump();
  EXPECT_EQ(j.value("worker_id", ""), "A");
  EXPECT_EQ(j.value("attempts", -1), 1);
  EXPECT_EQ(sweep(api, sweep_id).value("state", ""), "running");

  Reply r = hb(id, "A", a1);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("continue", false), true) << r.describe();
  j = job(api, id);
  ASSERT_TRUE(j["progress"].is_object()) << j.dump();
  EXPECT_DOUBLE_EQ(j["progress"].value("fraction", -1.0), 0.25) << j.dump();
  EXPECT_NEAR(sweep(api, sweep_id).value("progress", -1.0), 0.25, 1e-9) << "Σ running fraction / total";

  r = hb(id, "B", a1);  // not B's attempt
  EXPECT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("continue", true), false) << r.describe();
  EXPECT_EQ(r.json.value("reason", ""), "lease lost") << r.describe();
  EXPECT_EQ(claim("B").status, 204) << "the only job is running";

  // A retryable failure requeues it.
  r = api.post(job_path(id, "failure"), {{"worker_id", "A"}, {"attempt", a1},
                                         {"error", {{"error", "boom"}, {"kind", "error"}}}, {"retryable", true}});
  EXPECT_EQ(r.status, 200) << r.describe();
  j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "queued") << j.dump();
  EXPECT_EQ(j.value("attempts", -1), 1) << j.dump();
  // The same report again: that attempt is no longer current.
  r = api.post(job_path(id, "failure"), {{"worker_id", "A"}, {"attempt", a1},
                                         {"error", {{"error", "boom"}, {"kind", "error"}}}, {"retryable", false}});
  EXPECT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("ignored", false), true) << r.describe();
  EXPECT_EQ(job(api, id).value("state", ""), "queued");

  // Claimed and released: back to the queue, the attempt not counted.
  c = claim("B");
  ASSERT_EQ(c.status, 200) << c.describe();
  const Json a2 = c.json["job"]["attempt"];
  EXPECT_EQ(a2, 2);
  r = api.post(job_path(id, "release"), {{"worker_id", "B"}, {"attempt", a2}});
  EXPECT_EQ(r.status, 200) << r.describe();
  j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "queued") << j.dump();
  EXPECT_EQ(j.value("attempts", -1), 1) << "a release does not count the attempt: " << j.dump();

  // A failure that is not retryable fails the job at once, with the reason kept.
  c = claim("A");
  ASSERT_EQ(c.status, 200) << c.describe();
  const Json a3 = c.json["job"]["attempt"];
  r = api.post(job_path(id, "failure"),
               {{"worker_id", "A"}, {"attempt", a3},
                {"error", {{"error", "n: must be a multiple of 4"}, {"kind", "invalid_parameter"}, {"field", "n"}}},
                {"retryable", false}});
  EXPECT_EQ(r.status, 200) << r.describe();
  j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "failed") << j.dump();
  ASSERT_TRUE(j["error"].is_string()) << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("multiple of 4"), std::string::npos) << j.dump();
  Json s = sweep(api, sweep_id);
  EXPECT_EQ(s.value("state", ""), "failed") << s.dump();
  EXPECT_EQ(s["counts"].value("failed", -1), 1) << s.dump();

  // Retry: failed jobs go back with attempts reset; a second retry finds none.
  r = api.post("/api/sweeps/" + std::to_string(sweep_id) + "/retry", Json::object());
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("requeued", -1), 1) << r.describe();
  j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "queued") << j.dump();
  EXPECT_EQ(j.value("attempts", -1), 0) << j.dump();
  r = api.post("/api/sweeps/" + std::to_string(sweep_id) + "/retry", Json::object());
  EXPECT_EQ(r.status, 409) << r.describe();

  // Finally a result; the same result again is a duplicate, stored once.
  c = claim("A");
  ASSERT_EQ(c.status, 200) << c.describe();
  const Json a4 = c.json["job"]["attempt"];
  const Json body = {{"worker_id", "A"}, {"attempt", a4},
                     {"result", fake_result(c.json["job"]["params"], engine, 0.0125)},
                     {"provenance", provenance(engine)}};
  r = api.post(job_path(id, "result"), body);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", false), true) << r.describe();
  EXPECT_EQ(r.json.value("duplicate", true), false) << r.describe();
  r = api.post(job_path(id, "result"), body);
  EXPECT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("duplicate", false), true) << r.describe();
  j = job(api, id);
  EXPECT_EQ(j.value("state", ""), "done") << j.dump();
  EXPECT_TRUE(j["error"].is_null()) << j.dump();
  EXPECT_DOUBLE_EQ(j["result"].value("delta_phi", 0.0), 0.0125);
  ASSERT_TRUE(j["provenance"].is_object()) << j.dump();
  EXPECT_EQ(j["provenance"].value("worker_id", ""), "A");
  EXPECT_EQ(j["provenance"].value("host", ""), "test-host");
  EXPECT_EQ(j["provenance"].value("engine_version", ""), version);
  s = sweep(api, sweep_id);
  EXPECT_EQ(s.value("state", ""), "done") << s.dump();
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 1);
}

// Leases: a claim nobody heartbeats goes back to the queue; after --max-attempts claims the job
// fails with the reason kept; a result delivered after the lease was lost is still stored.
TEST_F(WorkerRoutes, LeaseExpiryRequeuesThenFailsAndLateResultsCount) {
  Server& server = start_server({.workers = 0, .lease_s = 1, .extra = {"--max-attempts", "2"}});
  Api& api = server.api();
  const Json engine = engine_of(api);
  const std::string version = engine.at("version");
  const auto claim = [&](const std::string& w) { return api.post("/api/worker/claim", claim_body(w, version)); };
  const auto state_becomes = [&](long long id, const std::string& state) {
    Json j;
    const bool ok = wait_until([&] { return (j = job(api, id))["state"] == state; }, 15s, 100ms);
    EXPECT_TRUE(ok) << "job " << id << " never became " << state << ": " << j.dump().substr(0, 1000);
    return j;
  };

  // One job, claimed twice and never heartbeated: queued after the first lease, failed after the second.
  const long long s1 = submit(api, {{"name", "expire"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  Reply c = claim("A");
  ASSERT_EQ(c.status, 200) << c.describe();
  const long long x = c.json["job"]["id"];
  const Json ax = c.json["job"]["attempt"];
  EXPECT_EQ(c.json.value("lease_s", 0.0), 1.0);
  Json j = state_becomes(x, "queued");
  EXPECT_EQ(j.value("attempts", -1), 1) << j.dump();
  Reply r = api.post(job_path(x, "heartbeat"), {{"worker_id", "A"}, {"attempt", ax}, {"progress", Json::object()}});
  EXPECT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("continue", true), false) << r.describe();
  EXPECT_EQ(r.json.value("reason", ""), "lease lost") << r.describe();
  c = claim("B");
  ASSERT_EQ(c.status, 200) << c.describe();
  EXPECT_EQ(c.json["job"].value("id", -1LL), x);
  j = state_becomes(x, "failed");
  EXPECT_EQ(j.value("attempts", -1), 2) << j.dump();
  EXPECT_TRUE(j["error"].is_string() && !j["error"].get<std::string>().empty()) << "the reason is kept: " << j.dump();
  EXPECT_EQ(sweep(api, s1).value("state", ""), "failed");

  // Another job: A's lease runs out, B claims it, then A's result arrives and is stored anyway.
  const long long s2 = submit(api, {{"name", "late"}, {"mu", {0.3}}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  c = claim("A");
  ASSERT_EQ(c.status, 200) << c.describe();
  const long long z = c.json["job"]["id"];
  const Json az = c.json["job"]["attempt"];
  const Json params = c.json["job"]["params"];
  state_becomes(z, "queued");
  c = claim("B");
  ASSERT_EQ(c.status, 200) << c.describe();
  ASSERT_EQ(c.json["job"].value("id", -1LL), z);
  const Json bz = c.json["job"]["attempt"];
  r = api.post(job_path(z, "result"), {{"worker_id", "A"}, {"attempt", az},
                                       {"result", fake_result(params, engine, 0.02)},
                                       {"provenance", provenance(engine)}});
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", false), true) << r.describe();
  j = job(api, z);
  EXPECT_EQ(j.value("state", ""), "done") << j.dump().substr(0, 1000);
  r = api.post(job_path(z, "heartbeat"), {{"worker_id", "B"}, {"attempt", bz}, {"progress", Json::object()}});
  EXPECT_EQ(r.json.value("continue", true), false) << "B's run is moot once the job is done: " << r.describe();
  r = api.post(job_path(z, "result"), {{"worker_id", "B"}, {"attempt", bz},
                                       {"result", fake_result(params, engine, 0.02)},
                                       {"provenance", provenance(engine)}});
  EXPECT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("duplicate", false), true) << r.describe();
  EXPECT_EQ(sweep(api, s2).value("state", ""), "done");
  EXPECT_EQ(results(api, "sweep=" + std::to_string(s2)).size(), 1u);
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 1);
}

}  // namespace
}  // namespace svc
