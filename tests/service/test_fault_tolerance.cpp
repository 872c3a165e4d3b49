// Processes that die: a standalone worker, a local worker, the server (SIGKILL), and the
// server stopped gracefully (SIGTERM). Leases, restarts, PDEATHSIG and release (server/API.md).
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "harness.hpp"

namespace svc {
namespace {

std::string ids(const std::vector<pid_t>& pids) {
  std::string s;
  for (pid_t p : pids) {  // appended piecewise: "a" + to_string(…) trips a false -Wrestrict in GCC 12
    if (!s.empty()) s += ' ';
    s += std::to_string(p);
  }
  return s;
}

// Whether a job's reported progress has come to `fraction` (a held run reports the fraction
// it is held at).
bool progress_at_least(const Json& job, double fraction) {
  const Json& p = job.contains("progress") ? job["progress"] : Json();
  return p.is_object() && finite_number(p.value("fraction", Json())) && p["fraction"].get<double>() >= fraction;
}

// The running jobs of a sweep whose worker has reported progress of at least `fraction`.
std::vector<Json> running_at_least(Api& api, long long sweep_id, double fraction) {
  std::vector<Json> out;
  for (const auto& j : sweep_jobs(api, sweep_id, "running"))
    if (progress_at_least(j, fraction)) out.push_back(j);
  return out;
}

void expect_one_row_per_job(Api& api, long long sweep_id, std::size_t jobs) {
  const auto rows = results(api, "sweep=" + std::to_string(sweep_id));
  EXPECT_EQ(rows.size(), jobs);
  std::set<long long> job_ids;
  std::set<std::tuple<double, double, double, long long>> combos;
  for (const auto& r : rows) {
    job_ids.insert(r["job_id"].get<long long>());
    combos.insert({r["pressure"].get<double>(), r["gamma"].get<double>(), r["mu"].get<double>(),
                   r["seed"].get<long long>()});
  }
  EXPECT_EQ(job_ids.size(), jobs) << "a job id appears twice";
  EXPECT_EQ(combos.size(), jobs) << "a parameter combination appears twice";
  const Json page = api.get_ok("/api/results?sweep=" + std::to_string(sweep_id));
  EXPECT_EQ(page.value("total", -1), static_cast<int>(jobs)) << page.dump().substr(0, 500);
  // Every stored result (no sweep filter): one per identity, and all identities are distinct here.
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), static_cast<int>(jobs));
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

class FaultTolerance : public ServiceTest {};

// Test 2: a standalone worker SIGKILLed mid-job; the lease runs out, another worker finishes.
TEST_F(FaultTolerance, WorkerKilledMidJobIsRetried) {
  Server& server = start_server({.workers = 0, .lease_s = 2});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "kill-worker"}, {"preset", "draft"}, {"params", slow_params()}});
  ASSERT_EQ(answer.value("jobs", -1), 1) << answer.dump();
  const long long sweep_id = answer["id"];
  const long long job_id = sweep_jobs(api, sweep_id).at(0)["id"];

  // Held half-way until it is killed: the kill comes mid-job however fast the engine is. No
  // checkpoints (the hold would write one), so the retry starts from zero, as after a crash
  // before any checkpoint.
  Child& first = start_worker(server, "w-first", {"--checkpoint-every-s", "0"}, hold_env(0.5));
  Json seen;
  ASSERT_TRUE(wait_until([&] {
    seen = job(api, job_id);
    return holds_in(first.log()) == 1 && seen["state"] == "running" && progress_at_least(seen, 0.5);
  }, 120s, 50ms)) << "never held half-way with its progress reported; last: " << seen.dump().substr(0, 1000)
                  << "\nworker log:\n" << tail(first.log(), 20);
  EXPECT_EQ(seen.value("worker_id", ""), "w-first");
  EXPECT_LT(seen["progress"]["fraction"].get<double>(), 1.0);
  first.signal(SIGKILL);
  ASSERT_TRUE(first.wait(5s)) << "the worker did not die";

  start_worker(server, "w-second");
  const Json done = wait_sweep_state(api, sweep_id, "done", 120s);
  EXPECT_EQ(done["counts"].value("done", -1), 1) << done.dump();
  const Json j = job(api, job_id);
  EXPECT_EQ(j.value("attempts", -1), 2) << j.dump().substr(0, 1000);
  EXPECT_EQ(j.value("worker_id", ""), "w-second");
  ASSERT_TRUE(j["provenance"].is_object()) << j.dump().substr(0, 1000);
  EXPECT_EQ(j["provenance"].value("worker_id", ""), "w-second");
  expect_one_row_per_job(api, sweep_id, 1);
}

// An unstable run (issue 6): the engine's health check stops it, the worker reports a failure
// that is not retryable, and the job is failed at its first attempt with the engine's message
// as its reason — not requeued as if the worker had crashed (max_attempts 3 here). The bound
// is the job's own max_overlap: 0.001 is passed in the growth of any packing, so the run is
// unstable for real, through the same check that guards every run.
TEST_F(FaultTolerance, UnstableRunFailsAtOnceWithItsReason) {
  Server& server = start_server({.workers = 1, .lease_s = 1, .extra = {"--max-attempts", "3"}});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "unstable"}, {"preset", "draft"},
                                   {"params", {{"n", 40}, {"max_overlap", 0.001}}}});
  ASSERT_EQ(answer.value("jobs", -1), 1) << answer.dump();
  const long long sweep_id = answer["id"];
  const long long job_id = sweep_jobs(api, sweep_id).at(0)["id"];
  const Json summary = wait_sweep_state(api, sweep_id, "failed", 60s);
  EXPECT_EQ(summary["counts"].value("failed", -1), 1) << summary.dump();
  const Json j = job(api, job_id);
  EXPECT_EQ(j.value("state", ""), "failed") << j.dump().substr(0, 1000);
  EXPECT_EQ(j.value("attempts", -1), 1) << "an unstable run was retried: " << j.dump().substr(0, 1000);
  const std::string reason = j["error"].is_string() ? j["error"].get<std::string>() : j["error"].dump();
  EXPECT_NE(reason.find("unstable: overlap"), std::string::npos) << reason;
  EXPECT_NE(reason.find("exceeds the bound 0.001"), std::string::npos) << reason;
  EXPECT_NE(reason.find("at step "), std::string::npos) << reason;
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 0) << "an unstable run left a result";
  // And it stays failed: a second look after a lease's worth of time finds it unchanged.
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(job(api, job_id).value("attempts", -1), 1);
}

// Test 3: a local worker (a child of the server) SIGKILLed: the server starts a new one.
TEST_F(FaultTolerance, LocalWorkerKilledIsRestarted) {
  // Every run holds half-way until `release` exists: the victim is killed in the middle of its
  // job, which is then still to be run again, however fast the engine is.
  const std::string release = dir_ / "release";
  Server& server = start_server({.workers = 2, .lease_s = 2, .env = hold_env(0.5, release)});
  Api& api = server.api();
  std::vector<pid_t> before;
  ASSERT_TRUE(wait_until([&] { return (before = server.worker_pids()).size() == 2; }, 60s))
      << "local workers: " << ids(server.worker_pids());

  const Json answer = submit(api, {{"name", "kill-local"}, {"mu", {0.1, 0.5, 1.0}}, {"preset", "draft"},
                                   {"params", medium_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 3);

  // A worker held in the middle of a job (its heartbeat says half-way): find its pid by its --id.
  std::vector<Json> running;
  ASSERT_TRUE(wait_until([&] { return !(running = running_at_least(api, sweep_id, 0.5)).empty(); }, 120s))
      << sweep(api, sweep_id).dump() << "\nserver log:\n" << tail(server.proc().log(), 20);
  const std::string victim_id = running[0].value("worker_id", "");
  const long long victim_job = running[0]["id"];
  pid_t victim = -1;
  for (pid_t p : server.worker_pids()) {
    const std::string cmd = proc_cmdline(p) + " ";
    if (cmd.find("--id " + victim_id + " ") != std::string::npos || cmd.find("--id=" + victim_id + " ") != std::string::npos)
      victim = p;
  }
  ASSERT_GT(victim, 0) << "no local worker runs with --id " << victim_id << " among " << ids(server.worker_pids());
  ASSERT_EQ(::kill(victim, SIGKILL), 0);

  std::vector<pid_t> after;
  ASSERT_TRUE(wait_until([&] {
    after = server.worker_pids();
    return after.size() == 2 && std::find(after.begin(), after.end(), victim) == after.end();
  }, 60s)) << "before " << ids(before) << ", killed " << victim << ", now " << ids(after);
  EXPECT_TRUE(server.proc().running());

  // Restarted: now every held run may go on, the killed job's next attempt included.
  create_file(release);
  const Json done = wait_sweep_state(api, sweep_id, "done", 120s);
  EXPECT_EQ(done["counts"].value("done", -1), 3) << done.dump();
  EXPECT_EQ(done["counts"].value("failed", -1), 0) << done.dump();
  EXPECT_GE(job(api, victim_job).value("attempts", -1), 2) << "the killed job ran again";
  expect_one_row_per_job(api, sweep_id, 3);
  EXPECT_EQ(api.get_ok("/api/health")["workers"].value("local", -1), 2);
}

// Test 4: the server SIGKILLed mid-sweep and restarted on the same database.
TEST_F(FaultTolerance, ServerKilledMidSweepKeepsResults) {
  // The first server's workers hold every run half-way while `release` is absent. Once both
  // first runs are held, the file lets them go on and is removed again as soon as they did, so
  // the later runs hold: two results are in and the sweep is still mid-way when the server is
  // killed, however fast the engine is (only a worker running two whole jobs in the few
  // milliseconds before the removal could change that).
  const std::string release = dir_ / "release";
  Server& first = start_server({.workers = 2, .lease_s = 2, .env = hold_env(0.5, release)});
  Api& api1 = first.api();
  const Json answer = submit(api1, {{"name", "kill-server"}, {"mu", {0.0, 0.1, 0.2, 0.5, 1.0, 2.0}},
                                    {"preset", "draft"}, {"params", medium_params()}});
  const long long sweep_id = answer["id"];
  const std::size_t jobs = answer["jobs"];
  ASSERT_EQ(jobs, 6u);

  ASSERT_TRUE(wait_until([&] { return holds_in(first.proc().log()) >= 2; }, 120s))
      << "the two local workers did not both hold a run; " << sweep(api1, sweep_id).dump()
      << "\nserver log:\n" << tail(first.proc().log(), 20);
  create_file(release);
  ASSERT_TRUE(wait_until([&] { return releases_in(first.proc().log()) >= 2; }, 60s, 5ms))
      << "the held runs were not released; server log:\n" << tail(first.proc().log(), 20);
  std::filesystem::remove(release);
  Json s;
  ASSERT_TRUE(wait_until([&] {
    s = sweep(api1, sweep_id);
    return s["counts"].value("done", 0) >= 2;
  }, 120s, 100ms)) << s.dump();
  const auto before = results(api1, "sweep=" + std::to_string(sweep_id));
  const std::vector<pid_t> local = first.worker_pids();
  ASSERT_NE(sweep(api1, sweep_id).value("state", ""), "done") << "the sweep finished before the kill";
  EXPECT_FALSE(local.empty());
  ASSERT_GE(before.size(), 2u);

  first.proc().signal(SIGKILL);
  ASSERT_TRUE(first.proc().wait(5s));
  // No orphans: the local workers get PDEATHSIG and exit.
  EXPECT_TRUE(wait_until([&] { return std::all_of(local.begin(), local.end(), pid_gone); }, 10s))
      << "local workers still alive after the server died: " << [&] {
           std::string s;
           for (pid_t p : local)
             if (!pid_gone(p)) s += std::to_string(p) + " (" + proc_cmdline(p) + ") ";
           return s;
         }();

  Server& second = start_server({.workers = 2, .lease_s = 2});
  Api& api2 = second.api();
  std::map<long long, double> after;
  for (const auto& r : results(api2, "sweep=" + std::to_string(sweep_id)))
    after[r["job_id"].get<long long>()] = r["delta_phi"].get<double>();
  for (const auto& r : before) {
    const long long id = r["job_id"];
    ASSERT_TRUE(after.count(id)) << "result of job " << id << " lost with the server";
    const double a = r["delta_phi"].get<double>(), b = after[id];
    EXPECT_NEAR(a, b, 1e-9 * std::abs(a)) << "job " << id;
  }

  const Json done = wait_sweep_state(api2, sweep_id, "done", 120s);
  EXPECT_EQ(done["counts"].value("done", -1), 6) << done.dump();
  EXPECT_EQ(done["counts"].value("failed", -1), 0) << done.dump();
  expect_one_row_per_job(api2, sweep_id, jobs);
}

// Test 5: the server SIGKILLed while a standalone worker runs a job; the worker finishes it,
// cannot deliver, keeps the result and retries (backing off up to --max-backoff-s, forever)
// until the server comes back on the same address and database; the kept result is the one
// stored. The run is held half-way until the server is dead, so its result is computed while
// the server is away however fast the engine is. The lease outlasts the outage by far (120 s;
// the run's second half takes seconds), so this is the late-result path and not an expired
// lease: when the server returns, the job is still `running` under the first claim.
//
// Variant not covered here: a lease shorter than the outage (say --lease-s 2). Then the
// restarted server's lease check requeues the job (attempts stays 1, worker_id cleared, error
// "lease expired ...") and the late result, "accepted even after the lease was lost", makes it
// done all the same. Right after a restart that check (every min(1 s, lease/4)) races the
// worker's retry (every 0.5 s), so a test of that path would first bring the server back on
// another port, one the worker does not know, wait there until the job is requeued, stop that
// server (SIGTERM) and only then start it again on the worker's port.
TEST_F(FaultTolerance, RemoteWorkerKeepsItsResultUntilTheServerReturns) {
  const ServerOptions options{.workers = 0, .lease_s = 120, .port = free_port()};
  Server& first = start_server(options);
  ASSERT_EQ(first.port(), options.port);
  Api& api1 = first.api();
  const Json answer = submit(api1, {{"name", "server-away"}, {"preset", "draft"}, {"params", slow_params()}});
  ASSERT_EQ(answer.value("jobs", -1), 1) << answer.dump();
  const long long sweep_id = answer["id"];
  const long long job_id = sweep_jobs(api1, sweep_id).at(0)["id"];
  const std::string id = std::to_string(job_id);

  const std::string worker_id = "w-remote";
  // No checkpoints: the hold would write one, and this test is about the result alone.
  const std::string release = dir_ / "release";
  Child& worker = start_worker(first, worker_id, {"--max-backoff-s", "0.5", "--checkpoint-every-s", "0"},
                               hold_env(0.5, release));
  // Held is enough, no progress to wait for (with this lease the first heartbeat, lease/3,
  // comes 40 s on). `running` alone is not: the server commits the claim before its answer
  // reaches the worker, and a kill in between leaves the worker without the job. Its log
  // lines "claimed job N" and the hold's say it has it and runs it.
  const std::string claimed_line = "claimed job " + id + " (attempt 1)";
  ASSERT_TRUE(wait_until([&] {
    const std::string log = worker.log();
    return (log.find(claimed_line) != std::string::npos && holds_in(log) == 1) || !worker.running();
  }, 120s, 20ms)) << "the worker did not claim the job and hold its run; job: " << job(api1, job_id).dump().substr(0, 1000)
                  << "\nworker log:\n" << tail(worker.log(), 20);
  ASSERT_TRUE(worker.running()) << describe_status(*worker.status()) << "; log:\n" << tail(worker.log(), 20);
  const Json seen = job(api1, job_id);
  EXPECT_EQ(seen.value("state", ""), "running") << seen.dump().substr(0, 1000);
  EXPECT_EQ(seen.value("worker_id", ""), worker_id);
  EXPECT_EQ(seen.value("attempts", -1), 1) << seen.dump().substr(0, 1000);

  first.proc().signal(SIGKILL);
  ASSERT_TRUE(first.proc().wait(5s)) << "the server did not die";
  const double killed_at = unix_now();
  create_file(release);

  // The worker runs the job to its end, and its first delivery fails: the server is gone.
  // (Its stderr is its log: "done job N in T s", then "result of job N failed (...); retry
  // in ...".) Bounded well past the run's second half.
  const std::string done_line = "done job " + id + " in ";
  const std::string failed_line = "result of job " + id + " failed (";
  const auto t0 = Clock::now();
  ASSERT_TRUE(wait_until([&] {
    const std::string log = worker.log();
    return (log.find(done_line) != std::string::npos && log.find(failed_line) != std::string::npos) ||
           !worker.running();
  }, 120s)) << "the worker did not finish the job within 120 s of the server's death; log:\n"
           << tail(worker.log(), 20);
  ASSERT_TRUE(worker.running()) << "the worker exited when the server vanished: "
                                << describe_status(*worker.status()) << "; log:\n" << tail(worker.log(), 20);
  std::printf("[info] job finished %.2f s after the server was killed\n", seconds_since(t0));
  // A few backed-off retries into the void: the worker keeps the result meanwhile.
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(worker.running()) << "the worker exited while the server was away: "
                                << describe_status(*worker.status()) << "; log:\n" << tail(worker.log(), 20);

  const double restarted_at = unix_now();
  Server& second = start_server(options);  // same port, same database
  ASSERT_EQ(second.port(), options.port);
  Api& api2 = second.api();

  Json j;
  const auto t1 = Clock::now();
  ASSERT_TRUE(wait_until([&] { return (j = job(api2, job_id))["state"] == "done"; }, 60s, 100ms))
      << "the kept result was not delivered within 60 s of the restart; job: " << j.dump().substr(0, 1000)
      << "\nworker log:\n" << tail(worker.log(), 20);
  std::printf("[info] result delivered %.2f s after the server was back\n", seconds_since(t1));
  EXPECT_EQ(j.value("attempts", -1), 1) << "the job ran again instead of keeping the result: " << j.dump().substr(0, 1000);
  // An expired lease would have cleared it (and requeued the job): the claim held throughout.
  EXPECT_EQ(j.value("worker_id", ""), worker_id)
      << "the lease ran out while the server was down; this test wants a longer one: " << j.dump().substr(0, 1000);
  EXPECT_TRUE(j["error"].is_null()) << j.dump().substr(0, 1000);
  ASSERT_TRUE(j["provenance"].is_object()) << j.dump().substr(0, 1000);
  EXPECT_EQ(j["provenance"].value("worker_id", ""), worker_id) << j["provenance"].dump();
  // Computed while the server was down: the kept result, not a new run.
  ASSERT_TRUE(is_unix_time(j["provenance"]["finished_at"])) << j["provenance"].dump();
  const double finished_at = j["provenance"]["finished_at"].get<double>();
  EXPECT_GT(finished_at, killed_at) << j["provenance"].dump();
  EXPECT_LT(finished_at, restarted_at) << j["provenance"].dump();
  // The server commits the result before its answer reaches the worker, which logs then.
  const std::string delivered_line = "result of job " + id + " delivered after ";
  EXPECT_TRUE(wait_until([&] { return worker.log().find(delivered_line) != std::string::npos; }, 60s))
      << "no backed-off retry delivered it; log:\n" << tail(worker.log(), 20);

  const Json s = sweep(api2, sweep_id);
  EXPECT_EQ(s.value("state", ""), "done") << s.dump();
  EXPECT_EQ(s["counts"].value("done", -1), 1) << s.dump();
  expect_one_row_per_job(api2, sweep_id, 1);
  EXPECT_TRUE(worker.running()) << "the worker exited after the server came back: "
                                << describe_status(*worker.status()) << "; log:\n" << tail(worker.log(), 20);

  // And it is back at work: it takes the next job from the restarted server.
  const long long next_id = submit(api2, {{"name", "after-return"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  wait_sweep_state(api2, next_id, "done", 60s);
  const auto next = sweep_jobs(api2, next_id);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].value("worker_id", ""), worker_id);
  EXPECT_TRUE(worker.running());
}

// Test 6: SIGTERM while jobs run: exit 0, workers gone, running jobs released (not failed).
TEST_F(FaultTolerance, GracefulStopReleasesRunningJobs) {
  // The first server's workers hold their runs half-way until stopped: both jobs run at once
  // when the SIGTERM comes, however fast the engine is (the workers claim up to a poll apart).
  Server& first = start_server({.workers = 2, .lease_s = 30, .env = hold_env(0.5)});
  Api& api1 = first.api();
  const Json answer = submit(api1, {{"name", "sigterm"}, {"mu", {0.1, 1.0}}, {"preset", "draft"},
                                    {"params", slow_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 2);

  // Both claimed and held. (No progress to wait for: with a 30 s lease the first heartbeat
  // comes after 10 s. The hold lines, in the server's log with its workers', say both runs
  // are under way.)
  std::vector<Json> running;
  ASSERT_TRUE(wait_until([&] {
    return holds_in(first.proc().log()) == 2 && (running = sweep_jobs(api1, sweep_id, "running")).size() == 2;
  }, 120s, 20ms)) << sweep(api1, sweep_id).dump() << "\nserver log:\n" << tail(first.proc().log(), 20);
  const std::vector<pid_t> local = first.worker_pids();
  EXPECT_EQ(local.size(), 2u);

  const auto t0 = Clock::now();
  first.proc().signal(SIGTERM);
  const auto status = first.proc().wait(20s);
  ASSERT_TRUE(status) << "the server did not exit within 20 s of SIGTERM";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << describe_status(*status);
  std::printf("[info] server exited %.2f s after SIGTERM\n", seconds_since(t0));
  EXPECT_TRUE(wait_until([&] { return std::all_of(local.begin(), local.end(), pid_gone); }, 5s))
      << "local workers outlived the server";

  // Restarted without workers, so nothing picks the jobs up before we look. With a 30 s lease,
  // an expired lease cannot be what put them back.
  Server& second = start_server({.workers = 0, .lease_s = 30});
  Api& api2 = second.api();
  for (const auto& r : running) {
    const long long id = r["id"];
    Json j;
    EXPECT_TRUE(wait_until([&] { return (j = job(api2, id))["state"] == "queued"; }, 3s))
        << "job " << id << " not released: " << j.dump().substr(0, 1000);
    EXPECT_TRUE(j["error"].is_null()) << j.dump().substr(0, 1000);
    EXPECT_EQ(j.value("attempts", -1), 0) << "a release does not count the attempt";
  }
  const Json s = sweep(api2, sweep_id);
  EXPECT_EQ(s["counts"].value("failed", -1), 0) << s.dump();
  EXPECT_EQ(s["counts"].value("running", -1), 0) << s.dump();
  EXPECT_EQ(s["counts"].value("queued", -1), 2) << s.dump();

  start_worker(second, "after-1");
  start_worker(second, "after-2");
  const Json done = wait_sweep_state(api2, sweep_id, "done", 120s);
  EXPECT_EQ(done["counts"].value("done", -1), 2) << done.dump();
  expect_one_row_per_job(api2, sweep_id, 2);
}

}  // namespace
}  // namespace svc
