// Offline mode (server/API.md, "Offline batches"): queued jobs exported to a file, run by the
// real `dilatancy-run --batch`, the results imported (twice), each stored once; an import whose
// result answers another job is refused whole. And the claims of pilots with a time budget.
#include <sys/wait.h>

#include <fstream>
#include <set>
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::trunc);
  f << text;
  if (!f.flush()) throw std::runtime_error("cannot write " + path);
}

class Offline : public ServiceTest {
 protected:
  // Runs dilatancy-run --batch BATCH --out RESULTS; its exit status.
  int run_batch(const std::string& batch, const std::string& out) {
    Child run("batch", {DILATANCY_RUN_BIN, "--batch", batch, "--out", out, "--quiet"}, dir_ / "batch.log");
    const auto status = run.wait(120s);
    if (!status) throw std::runtime_error("dilatancy-run --batch did not end within 120 s");
    if (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0) ADD_FAILURE() << describe_status(*status) << ": " << run.log();
    return WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }
};

TEST_F(Offline, ExportRunImportImportAgainStoresEachResultOnce) {
  Server& server = start_server({.workers = 0, .token = "tok"});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "offline"}, {"mu", {0.1, 0.5, 1.0}}, {"preset", "draft"},
                                   {"params", tiny_params()}});
  const long long sweep_id = answer["id"];
  ASSERT_EQ(answer.value("jobs", -1), 3);

  const Json batch = api.post_ok("/api/offline/export", {{"limit", 10}, {"lease_s", 3600}});
  ASSERT_EQ(batch.value("format", ""), "dilatancy-batch") << batch.dump();
  ASSERT_EQ(batch["jobs"].size(), 3u) << batch.dump();
  const long long export_id = batch["export_id"];
  // Leased to the export: running under its worker id, invisible to other claims.
  for (const Json& j : sweep_jobs(api, sweep_id)) {
    EXPECT_EQ(j.value("state", ""), "running") << j.dump();
    EXPECT_EQ(j.value("worker_id", ""), "export-" + std::to_string(export_id)) << j.dump();
    EXPECT_EQ(j.value("host", ""), "offline") << j.dump();
  }
  Reply none = api.post("/api/worker/claim", {{"worker_id", "w"}, {"host", "h"},
                                              {"engine_version", batch["engine_version"]}});
  EXPECT_EQ(none.status, 204) << none.describe();
  const Json empty = api.post_ok("/api/offline/export", {{"limit", 10}, {"lease_s", 3600}});
  EXPECT_TRUE(empty["jobs"].empty()) << empty.dump();

  write_file(dir_ / "batch.json", batch.dump());
  ASSERT_EQ(run_batch(dir_ / "batch.json", dir_ / "results.json"), 0);
  const std::string text = read_file(dir_ / "results.json");
  const Json parsed = Json::parse(text);
  ASSERT_EQ(parsed["results"].size(), 3u);
  EXPECT_TRUE(parsed["failures"].empty()) << parsed["failures"].dump();

  Reply r = api.post_raw("/api/offline/import", text);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", -1), 3) << r.describe();
  EXPECT_EQ(r.json.value("duplicates", -1), 0) << r.describe();
  const Json done = wait_sweep_state(api, sweep_id, "done", 5s);
  EXPECT_EQ(done["counts"].value("done", -1), 3) << done.dump();

  // Again: idempotent.
  r = api.post_raw("/api/offline/import", text);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", -1), 0) << r.describe();
  EXPECT_EQ(r.json.value("duplicates", -1), 3) << r.describe();
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 3);
  const auto rows = results(api, "sweep=" + std::to_string(sweep_id));
  std::set<long long> jobs;
  for (const Json& row : rows) jobs.insert(row.value("job_id", -1LL));
  EXPECT_EQ(jobs.size(), 3u);
  // The numbers are the batch's: δφ of each job equals the file's.
  for (const Json& res : parsed["results"]) {
    const Json j = job(api, res["job_id"]);
    EXPECT_EQ(j["result"]["delta_phi"], res["result"]["delta_phi"]) << j.dump().substr(0, 400);
    EXPECT_EQ(j["provenance"].value("worker_id", ""), "export-" + std::to_string(export_id));
  }

  // Without the token: refused.
  Api anonymous(server.port());
  EXPECT_EQ(anonymous.post_raw("/api/offline/import", text).status, 401);
  EXPECT_EQ(anonymous.post("/api/offline/export", {{"limit", 1}, {"lease_s", 60}}).status, 401);
}

TEST_F(Offline, AnImportWhoseResultAnswersAnotherJobIsRefusedWhole) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "swap"}, {"mu", {0.1, 1.0}}, {"preset", "draft"},
                                   {"params", tiny_params()}});
  const Json batch = api.post_ok("/api/offline/export", {{"limit", 10}, {"lease_s", 600}});
  ASSERT_EQ(batch["jobs"].size(), 2u);
  write_file(dir_ / "batch.json", batch.dump());
  ASSERT_EQ(run_batch(dir_ / "batch.json", dir_ / "results.json"), 0);
  Json file = Json::parse(read_file(dir_ / "results.json"));
  ASSERT_EQ(file["results"].size(), 2u);

  Json swapped = file;  // each result claims to answer the other job
  std::swap(swapped["results"][0]["job_id"], swapped["results"][1]["job_id"]);
  Reply r = api.post("/api/offline/import", swapped);
  EXPECT_EQ(r.status, 400) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "results[0].result.params") << r.describe();
  Json unknown = file;
  unknown["results"][1]["job_id"] = 999;
  r = api.post("/api/offline/import", unknown);
  EXPECT_EQ(r.status, 400) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "results[1].job_id") << r.describe();
  Json bad_number = file;
  bad_number["results"][1]["result"]["delta_phi"] = "big";
  r = api.post("/api/offline/import", bad_number);
  EXPECT_EQ(r.status, 400) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "results[1].result.delta_phi") << r.describe();
  // Nothing was stored by the refused imports, not even their valid first entries.
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 0);
  EXPECT_EQ(sweep(api, answer["id"])["counts"].value("running", -1), 2);

  r = api.post("/api/offline/import", file);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", -1), 2) << r.describe();
}

TEST_F(Offline, BadExportsAndBatchesAreRefused) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  submit(api, {{"name", "x"}, {"preset", "draft"}, {"params", tiny_params()}});
  const auto field_of = [&](const Json& body) {
    Reply r = api.post("/api/offline/export", body);
    EXPECT_EQ(r.status, r.json.value("field", "") == "sweep" ? 404 : 400) << r.describe();
    return r.json.value("field", "");
  };
  EXPECT_EQ(field_of({{"lease_s", 600}}), "limit");
  EXPECT_EQ(field_of({{"limit", 0}, {"lease_s", 600}}), "limit");
  EXPECT_EQ(field_of({{"limit", 1}, {"lease_s", 5}}), "lease_s");
  EXPECT_EQ(field_of({{"limit", 1}, {"lease_s", 600}, {"colour", 1}}), "colour");
  EXPECT_EQ(field_of({{"limit", 1}, {"lease_s", 600}, {"sweep", 42}}), "sweep");
  EXPECT_EQ(sweep(api, 1)["counts"].value("queued", -1), 1) << "a refused export leased nothing";

  // dilatancy-run refuses a malformed batch with exit 2, naming the field, writing nothing.
  const Json batch = api.post_ok("/api/offline/export", {{"limit", 1}, {"lease_s", 600}});
  Json bad = batch;
  bad["jobs"][0]["params"]["mu"] = -1;
  write_file(dir_ / "bad.json", bad.dump());
  Child run("bad-batch", {DILATANCY_RUN_BIN, "--batch", dir_ / "bad.json", "--out", dir_ / "out.json"},
            dir_ / "bad-batch.log");
  const auto status = run.wait(30s);
  ASSERT_TRUE(status);
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2) << describe_status(*status);
  EXPECT_NE(run.log().find("jobs[0].params.mu"), std::string::npos) << run.log();
  EXPECT_TRUE(read_file(dir_ / "out.json").empty()) << "wrote results for a refused batch";
}

// A pilot's claim carries its remaining seconds; the server hands out only a job whose estimate
// fits (API.md: estimated_s × 1.5 + 10 s ≤ remaining_s) and records host and Slurm job.
TEST_F(Offline, APilotClaimsOnlyAJobItCanFinish) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const std::string version = api.get_ok("/api/health")["engine"]["version"];
  // The standard preset (N = 2000): an estimate of minutes.
  submit(api, {{"name", "long"}, {"preset", "standard"}});
  const Json long_job = sweep_jobs(api, 1).at(0);
  const double estimate = long_job.value("estimated_s", 0.0);
  ASSERT_GT(estimate, 30) << long_job.dump();
  const Json claim = {{"worker_id", "pilot"}, {"host", "node7"}, {"engine_version", version},
                      {"slurm_job", "812_3"}};
  Json short_of = claim;
  short_of["remaining_s"] = estimate;  // the estimate alone, without the margin: too little
  Reply r = api.post("/api/worker/claim", short_of);
  EXPECT_EQ(r.status, 204) << r.describe();
  EXPECT_EQ(job(api, long_job["id"]).value("state", ""), "queued");

  // A short job submitted later, behind the long one in the queue, is the one it gets.
  submit(api, {{"name", "short"}, {"preset", "draft"}, {"params", tiny_params()}});
  r = api.post("/api/worker/claim", short_of);
  ASSERT_EQ(r.status, 200) << r.describe();
  const Json got = job(api, r.json["job"]["id"]);
  EXPECT_EQ(got.value("sweep_id", -1), 2) << got.dump();
  EXPECT_EQ(got.value("host", ""), "node7");
  EXPECT_EQ(got.value("slurm_job", ""), "812_3");

  Json enough = claim;
  enough["remaining_s"] = estimate * 1.5 + 11;
  r = api.post("/api/worker/claim", enough);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json["job"].value("id", -1), long_job.value("id", -2));

  // Bad values name their field.
  Json bad = claim;
  bad["remaining_s"] = -1;
  r = api.post("/api/worker/claim", bad);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.json.value("field", ""), "remaining_s") << r.describe();
  bad = claim;
  bad["slurm_job"] = "12; rm -rf /";
  r = api.post("/api/worker/claim", bad);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.json.value("field", ""), "slurm_job") << r.describe();
}

// The launcher's input is checked before anything runs (no Slurm needed for this).
TEST_F(Offline, BadPilotRequestsNameTheirField) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const auto field_of = [&](Json body) {
    Reply r = api.post("/api/slurm/pilots", body);
    EXPECT_EQ(r.status, 400) << r.describe();
    return r.json.value("field", "");
  };
  const Json ok = {{"pilots", 2}, {"time_limit", "10"}};
  const auto with = [&](const char* key, const Json& v) {
    Json b = ok;
    b[key] = v;
    return b;
  };
  EXPECT_EQ(field_of({{"time_limit", "10"}}), "pilots");
  EXPECT_EQ(field_of(with("pilots", 0)), "pilots");
  EXPECT_EQ(field_of(with("concurrent", 3)), "concurrent");
  EXPECT_EQ(field_of(with("time_limit", "ten")), "time_limit");
  EXPECT_EQ(field_of(with("time_limit", "0:30")), "time_limit");  // under a minute
  EXPECT_EQ(field_of(with("partition", "a b")), "partition");
  EXPECT_EQ(field_of(with("account", "$(id)")), "account");
  EXPECT_EQ(field_of(with("cpus_per_task", 0)), "cpus_per_task");
  EXPECT_EQ(field_of(with("server", "http://x'y:1")), "server");
  EXPECT_EQ(field_of(with("colour", 1)), "colour");
  Reply r = api.get("/api/slurm/pilots/12x");
  EXPECT_EQ(r.status, 404) << r.describe();
}

}  // namespace
}  // namespace svc
