// Pilot workers under a real Slurm (docs/clusters.md, "Clusters (Slurm) and offline nodes"): the
// one-node cluster of slurm_cluster.sh (SLURM_CONF), a real server on loopback with a
// temporary SQLite file, real pilots started by sbatch through dilatancy-slurm and through
// POST /api/slurm/pilots. Every pilot is cancelled (and every wait is bounded) before the
// server goes, so no pilot outlives its test.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

const std::string kToken = "slurm-test-token-5f1c";

class Slurm : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    if (!std::getenv("SLURM_CONF")) GTEST_SKIP() << "SLURM_CONF unset: run through ctest (slurm_cluster.sh)";
  }
  void TearDown() override {
    // Pilots first, while their server still answers: they release what they hold.
    run_tool({SCANCEL_BIN, "--user=" + user()}, 20s);
    wait_until([&] { return run_tool({SQUEUE_BIN, "-h", "-o", "%i"}, 10s).second.empty(); }, 30s, 200ms);
    ServiceTest::TearDown();
  }

  static std::string user() {
    const char* u = std::getenv("USER");
    return u && *u ? u : "root";
  }

  // Runs a program to its end (bounded); its exit code and output.
  std::pair<int, std::string> run_tool(const std::vector<std::string>& argv, std::chrono::milliseconds timeout) {
    const std::string name = "tool-" + std::to_string(++tools_);
    Child c(name, argv, dir_ / (name + ".log"));
    const auto status = c.wait(timeout);
    if (!status) throw std::runtime_error(argv[0] + " did not end in time");
    return {WIFEXITED(*status) ? WEXITSTATUS(*status) : -1, c.log()};
  }

  std::string token_file() {
    const std::string path = dir_ / "token";
    std::ofstream(path) << kToken << "\n";
    ::chmod(path.c_str(), 0600);
    return path;
  }

  // The tasks of an array as dilatancy-slurm status reports them.
  Json status(const std::string& array) {
    const auto [rc, out] = run_tool({DILATANCY_SLURM_BIN, "status", array}, 30s);
    if (rc != 0) throw std::runtime_error("dilatancy-slurm status: " + out);
    return Json::parse(out);
  }

  // The log of a pilot started through the API (the server's pilots write DB_DIR/slurm/,
  // sbatch --output=pilot-%A_%a.log), by its Slurm id ARRAY_TASK.
  std::string pilot_log(const std::string& slurm_job) { return read_file(dir_ / ("slurm/pilot-" + slurm_job + ".log")); }

  // The tail of every pilot's log, for failure messages.
  std::string pilot_logs() {
    std::string out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir_ / "slurm", ec))
      if (e.path().extension() == ".log")
        out += "--- " + e.path().filename().string() + ":\n" + tail(read_file(e.path()), 15) + "\n";
    return out.empty() ? "(no pilot logs)" : out;
  }

  void stop_a_pilot_mid_job(const std::vector<std::string>& how, int attempts);

  int tools_ = 0;
};

TEST_F(Slurm, ADraftSweepThroughTheLauncherCompletesWithEveryResultOnce) {
  Server& server = start_server({.workers = 0, .lease_s = 5, .token = kToken});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "slurm"}, {"mu", {0.1, 0.3, 0.5, 0.7, 0.9, 1.0}}, {"preset", "draft"},
                                   {"params", tiny_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 6);

  const auto t0 = Clock::now();
  const auto [rc, out] = run_tool({DILATANCY_SLURM_BIN, "submit", "--server", server.url(), "--pilots", "3",
                                   "--concurrent", "2", "--time-limit", "2", "--token-file", token_file(),
                                   "--dir", dir_ / "pilots", "--worker-bin", DILATANCY_WORKER_BIN},
                                  30s);
  ASSERT_EQ(rc, 0) << out;
  const Json submitted = Json::parse(out);
  const std::string array = submitted.value("array_job_id", "");
  ASSERT_FALSE(array.empty()) << out;
  EXPECT_EQ(read_file(submitted.value("script", "")).find(kToken), std::string::npos)
      << "the token is in the batch script";

  wait_sweep_state(api, sweep_id, "done", 120s);
  std::printf("[info] 6 jobs done through 3 pilots (2 at once) %.1f s after sbatch\n", seconds_since(t0));
  const auto jobs = sweep_jobs(api, sweep_id);
  ASSERT_EQ(jobs.size(), 6u);
  std::set<std::string> pilots;
  for (const Json& j : jobs) {
    EXPECT_EQ(j.value("state", ""), "done") << j.dump();
    EXPECT_FALSE(j.value("reused", true)) << j.dump();
    const std::string slurm_job = j.value("slurm_job", "");
    EXPECT_EQ(slurm_job.rfind(array + "_", 0), 0u) << "job " << j["id"] << " ran outside array " << array << ": " << j.dump();
    EXPECT_FALSE(j.value("host", "").empty()) << j.dump();
    pilots.insert(slurm_job);
    // The result's provenance names the pilot that computed it.
    const Json full = job(api, j["id"]);
    EXPECT_EQ(full["provenance"].value("slurm_job", ""), slurm_job) << full["provenance"].dump();
  }
  std::printf("[info] pilots that ran jobs: %zu\n", pilots.size());
  // Every result once: one stored result per job, each computed by its own job.
  const Json all = api.get_ok("/api/results");
  EXPECT_EQ(all.value("total", -1), 6) << all.dump().substr(0, 500);
  std::set<long long> computed_by;
  for (const Json& row : all["results"]) computed_by.insert(row.value("job_id", -1LL));
  EXPECT_EQ(computed_by.size(), 6u);

  // The pilots exit on their own once the queue is empty; scontrol reports them done.
  Json s;
  ASSERT_TRUE(wait_until([&] {
    s = status(array);
    return s["counts"].value("COMPLETED", 0) == 3;
  }, 60s, 500ms)) << s.dump();
  EXPECT_EQ(s["tasks"].size(), 3u) << s.dump();
}

// A pilot given 2 CPUs (--cpus-per-task 2) runs its worker with --threads 2: one job on both
// (issue 19). N = 2000 is the smallest bulk that takes two threads (1000 disks a thread).
TEST_F(Slurm, APilotWithTwoCpusRunsOneJobOnBothThreads) {
  Server& server = start_server({.workers = 0, .lease_s = 5, .token = kToken});
  Api& api = server.api();
  Json params = tiny_params();
  params["n"] = 2000;
  const Json answer = submit(api, {{"name", "threads"}, {"preset", "draft"}, {"params", params}});
  const long long sweep_id = answer["id"];
  const auto [rc, out] = run_tool({DILATANCY_SLURM_BIN, "submit", "--server", server.url(), "--pilots", "1",
                                   "--cpus-per-task", "2", "--time-limit", "3", "--token-file", token_file(),
                                   "--dir", dir_ / "pilots", "--worker-bin", DILATANCY_WORKER_BIN},
                                  30s);
  ASSERT_EQ(rc, 0) << out;
  const Json submitted = Json::parse(out);
  EXPECT_NE(read_file(submitted.value("script", "")).find("--threads 2"), std::string::npos)
      << read_file(submitted.value("script", ""));
  wait_sweep_state(api, sweep_id, "done", 150s);
  const auto jobs = sweep_jobs(api, sweep_id);
  ASSERT_EQ(jobs.size(), 1u);
  const Json full = job(api, jobs[0]["id"]);
  EXPECT_EQ(full["result"].value("threads", -1), 2) << full["result"].dump().substr(0, 400);
  EXPECT_TRUE(finite_number(full["result"].value("delta_phi", Json()))) << full["result"].dump().substr(0, 400);
  EXPECT_EQ(full["provenance"].value("slurm_job", "").rfind(submitted.value("array_job_id", "") + "_", 0), 0u)
      << full["provenance"].dump();
}

// Pilots submitted through the API run a sweep; once one is mid-job it gets `scancel HOW...
// PILOT`. The job must come back to the queue and be finished by another pilot of the array,
// as its attempt number `attempts` (1: released, uncounted; 2: its lease ran out).
//
// "Mid-job" is a state, not a guess at how long a job takes: the server's environment (which
// sbatch passes on to the pilots, --export=ALL being its default) holds every pilot's run once
// past half its job (the test hooks, dilatancy/test_hooks.hpp) until the test creates the
// release file, so the victim is still running at the scancel however fast the engine is. The
// file comes once the victim's job is back in the queue (or already with another pilot), so
// that the other pilots, held too, finish the sweep.
void Slurm::stop_a_pilot_mid_job(const std::vector<std::string>& how, int attempts) {
  const std::string release = dir_ / "release";
  Server& server = start_server({.workers = 0, .lease_s = 3, .token = kToken,
                                 .env = hold_env(0.5, release)});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "scancel"}, {"mu", {0.2, 0.4, 0.6, 0.8}}, {"preset", "draft"},
                                   {"params", slow_params()}});
  const long long sweep_id = answer["id"];
  // Through the API this time.
  Reply r = api.post("/api/slurm/pilots", {{"pilots", 3}, {"concurrent", 2}, {"time_limit", "3"}});
  ASSERT_EQ(r.status, 201) << r.describe();
  const std::string array = r.json.value("array_job_id", "");
  ASSERT_FALSE(array.empty()) << r.describe();

  // The victim: a job whose pilot says it is held and whose heartbeat brought the held
  // fraction (at least 0.5) to the server.
  Json victim;
  ASSERT_TRUE(wait_until([&] {
    for (const Json& j : sweep_jobs(api, sweep_id, "running")) {
      const Json& p = j["progress"];
      if (j["slurm_job"].is_string() && p.is_object() && finite_number(p.value("fraction", Json())) &&
          p["fraction"].get<double>() >= 0.5 &&
          holds_in(pilot_log(j["slurm_job"])) > 0) {
        victim = j;
        return true;
      }
    }
    return false;
  }, 90s, 100ms)) << "no pilot held mid-job (did sbatch pass the server's environment on?): "
                   << sweep(api, sweep_id).dump() << "\n" << pilot_logs();
  const std::string pilot = victim["slurm_job"];
  const long long victim_id = victim["id"];
  EXPECT_LT(victim["progress"]["fraction"].get<double>(), 0.9) << "cancelled too late to tell";
  std::vector<std::string> argv{SCANCEL_BIN};
  argv.insert(argv.end(), how.begin(), how.end());
  argv.push_back(pilot);
  const auto [rc, out] = run_tool(argv, 30s);
  ASSERT_EQ(rc, 0) << out;

  // Back in the queue: released by the stopped pilot, or its lease (3 s) ran out; or already
  // claimed by another pilot. Only then may the held runs go on.
  Json back;
  ASSERT_TRUE(wait_until([&] {
    back = job(api, victim_id);
    const std::string state = back.value("state", "");
    return state == "queued" || (state == "running" && back.value("slurm_job", "") != pilot);
  }, 60s, 100ms)) << "the stopped pilot's job never came back: " << back.dump().substr(0, 600) << "\n" << pilot_logs();
  create_file(release);

  wait_sweep_state(api, sweep_id, "done", 120s);
  const Json j = job(api, victim_id);
  EXPECT_EQ(j.value("state", ""), "done") << j.dump().substr(0, 600);
  EXPECT_NE(j.value("slurm_job", ""), pilot) << "the stopped pilot still finished it";
  EXPECT_EQ(j.value("attempts", -1), attempts) << j.dump().substr(0, 600);
  EXPECT_EQ(j["provenance"].value("slurm_job", ""), j.value("slurm_job", "")) << j["provenance"].dump();
  EXPECT_EQ(j["slurm_job"].get<std::string>().rfind(array + "_", 0), 0u) << j.dump().substr(0, 600);
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 4);
  for (const Json& other : sweep_jobs(api, sweep_id)) EXPECT_EQ(other.value("state", ""), "done") << other.dump();

  // The API reports the stopped pilot as ended, and cancels the array.
  const Json tasks = api.get_ok("/api/slurm/pilots/" + array);
  bool seen = false;
  for (const Json& t : tasks["tasks"])
    if (t.value("job_id", "") == pilot) {
      seen = true;
      const std::string state = t.value("state", "");
      EXPECT_TRUE(state == "CANCELLED" || state == "FAILED") << tasks.dump();
    }
  EXPECT_TRUE(seen) << tasks.dump();
  r = api.post("/api/slurm/pilots/" + array + "/cancel", Json::object());
  EXPECT_EQ(r.status, 200) << r.describe();
  r = api.get("/api/slurm/pilots/999999");
  EXPECT_EQ(r.status, 404) << r.describe();
}

TEST_F(Slurm, ScancelOfAPilotMidJobRequeuesTheJobAndAnotherPilotFinishesIt) {
  // SIGTERM (then SIGKILL after KillWait): the pilot releases its job at once.
  stop_a_pilot_mid_job({}, 1);
}

TEST_F(Slurm, APilotKilledOutrightCostsOnlyItsJobsLease) {
  // SIGKILL to the pilot itself, as when a node is lost: nothing is released; the lease (3 s)
  // runs out and another pilot takes the job, the attempt counted.
  stop_a_pilot_mid_job({"--batch", "--signal=KILL"}, 2);
}

// Pilots checkpoint (issue 16): one whose time limit is too short for its job takes it all
// the same, and before its budget ends checkpoints it and releases it (the attempt uncounted),
// for the next pilot to go on from.
TEST_F(Slurm, APilotHandsOnAJobItCannotFinishBeforeItsTimeLimit) {
  // The pilot's run (the server's environment reaches it through sbatch) holds at 5 % of the
  // job until its budget's final checkpoint ends the hold: it cannot finish within its 40 s
  // however fast the engine is (the paper preset is a few minutes here).
  Server& server = start_server({.workers = 0, .token = kToken, .env = hold_env(0.05)});
  Api& api = server.api();
  // The paper preset: an estimate of many minutes, against a pilot of one (40 s of budget).
  const Json answer = submit(api, {{"name", "too-long"}, {"preset", "paper"}});
  const long long sweep_id = answer["id"];
  const Json r = api.post_ok("/api/slurm/pilots", {{"pilots", 1}, {"time_limit", "1"}}, 201);
  const std::string array = r.value("array_job_id", "");
  Json s;
  // A minute of time limit, the checkpoint and Slurm's start and end: well within 150 s.
  ASSERT_TRUE(wait_until([&] {
    s = status(array);
    return s["counts"].value("COMPLETED", 0) == 1;
  }, 150s, 500ms)) << s.dump() << "\n" << pilot_logs();
  const Json j = sweep_jobs(api, sweep_id).at(0);
  EXPECT_EQ(j.value("state", ""), "queued") << j.dump();
  EXPECT_EQ(j.value("attempts", -1), 0) << j.dump();
  const Json full = job(api, j["id"]);
  ASSERT_TRUE(full["checkpoint"].is_object()) << "the pilot left no checkpoint: " << full.dump().substr(0, 800);
  EXPECT_GT(full["checkpoint"].value("step", 0LL), 0) << full["checkpoint"].dump();
  EXPECT_EQ(full["checkpoint"].value("attempt", -1), 1) << full["checkpoint"].dump();
}

}  // namespace
}  // namespace svc
