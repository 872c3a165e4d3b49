// The accuracy–cost study through the real service on tiny runs (issue 7; API.md, "Studies"):
// a study sweep expanded server-side, run by real workers, analysed by GET /api/sweeps/{id}/study
// with the errors checked against the stored results; the CPU time every result now carries;
// the presets' measured costs in GET /api/presets and in a sweep's ETA before it has jobs of its
// own.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

class Study : public ServiceTest {};

Json tiny_study() {
  return {{"name", "tiny study"},
          {"preset", "draft"},
          {"params", tiny_params()},
          {"pressure", {2e-3}},
          {"gamma", {1e-2}},
          {"mu", {1.0}},
          {"study",
           {{"knobs", {{"dt", {0.02, 0.05}}, {"n", {32, 64}}, {"seeds", {1, 2}}}}, {"presets", {"draft"}}}}};
}

TEST_F(Study, TinyStudyRunsAndItsErrorsAreTheResultsDistances) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();
  const Json answer = submit(api, tiny_study());
  // dt 0.02, the base (dt 0.05 = n 64 = seeds 1), n 32, seed 2, the draft preset.
  EXPECT_EQ(answer.value("jobs", -1), 5) << answer.dump();
  ASSERT_TRUE(finite_number(answer["estimated_cpu_s"])) << answer.dump();
  EXPECT_GT(answer["estimated_cpu_s"].get<double>(), 0) << answer.dump();
  const long long id = answer["id"];
  wait_sweep_state(api, id, "done", 120s);

  const Json study = api.get_ok("/api/sweeps/" + std::to_string(id) + "/study");
  EXPECT_EQ(study["complete"], true) << study.dump();
  EXPECT_EQ(study["jobs"], 5) << study.dump();
  ASSERT_EQ(study["references"].size(), 1u) << study.dump();
  EXPECT_EQ(study["references"][0]["mu"], 1.0);
  ASSERT_EQ(study["points"].size(), 7u) << study.dump();  // dt 2 + n 2 + seeds 2 + 1 preset

  // δφ of each job from /api/results, by its parameters.
  std::map<long long, Json> by_job;
  for (const Json& r : results(api, "sweep=" + std::to_string(id))) by_job[r["job_id"]] = r;
  ASSERT_EQ(by_job.size(), 5u);
  std::map<std::string, double> dphi, err, cpu;  // "dt=0.02", "n=32", "seed=2", "base", "draft"
  for (const auto& [job_id, r] : by_job) {
    const Json j = job(api, job_id);
    const Json& p = j["params"];
    std::string key = "base";
    if (p["dt"] == 0.02) key = "dt=0.02";
    else if (p["n"] == 32) key = "n=32";
    else if (p["seed"] == 2) key = "seed=2";
    else if (p["n"] == 400) key = "draft";
    dphi[key] = r["delta_phi"];
    err[key] = r["delta_phi_err"];
    // Every result carries the engine thread's CPU time, at most its wall time.
    ASSERT_TRUE(finite_number(j["provenance"]["cpu_time_s"])) << j["provenance"].dump();
    cpu[key] = j["provenance"]["cpu_time_s"];
    EXPECT_GT(cpu[key], 0);
    EXPECT_LE(cpu[key], j["provenance"]["wall_time_s"].get<double>() + 0.05) << j["provenance"].dump();
  }
  ASSERT_EQ(dphi.size(), 5u);

  const auto point = [&](const std::string& knob, double value) -> Json {
    for (const Json& p : study["points"])
      if (p["knob"] == knob && p["value"] == value) return p;
    ADD_FAILURE() << "no point " << knob << " " << value;
    return Json::object();
  };
  // dt: the accurate end is 0.02; the base's error is its distance to it.
  const Json dt_ref = point("dt", 0.02), dt = point("dt", 0.05);
  EXPECT_EQ(dt_ref["is_reference"], true);
  EXPECT_TRUE(dt_ref["error"].is_null());
  EXPECT_EQ(dt["is_reference"], false);
  const double e_dt = std::abs(dphi["base"] - dphi["dt=0.02"]);
  EXPECT_NEAR(dt["error"].get<double>(), e_dt, 1e-12);
  const double se_dt = std::hypot(err["base"], err["dt=0.02"]);
  EXPECT_NEAR(dt["combined_se"].get<double>(), se_dt, 1e-12 + 1e-9 * se_dt);
  EXPECT_EQ(dt["significant"], e_dt > 2 * se_dt);
  EXPECT_NEAR(dt["cpu_s"].get<double>(), cpu["base"], 1e-9);
  // n: the accurate end is the largest, 64 = the base.
  EXPECT_EQ(point("n", 64)["is_reference"], true);
  EXPECT_NEAR(point("n", 32)["error"].get<double>(), std::abs(dphi["n=32"] - dphi["base"]), 1e-12);
  // seeds: 2 seeds are the reference; their mean and standard error between the seeds.
  const Json s2 = point("seeds", 2);
  const double mean = 0.5 * (dphi["base"] + dphi["seed=2"]);
  EXPECT_NEAR(s2["delta_phi"].get<double>(), mean, 1e-12);
  EXPECT_NEAR(s2["delta_phi_se"].get<double>(), 0.5 * std::abs(dphi["base"] - dphi["seed=2"]), 1e-12);
  EXPECT_NEAR(s2["cpu_s"].get<double>(), cpu["base"] + cpu["seed=2"], 1e-9);
  EXPECT_NEAR(point("seeds", 1)["error"].get<double>(), std::abs(dphi["base"] - mean), 1e-12);
  // The one preset is the study's reference preset: its cost, its own standard error.
  ASSERT_EQ(study["presets"].size(), 1u);
  const Json& draft = study["presets"][0];
  EXPECT_EQ(draft["name"], "draft");
  EXPECT_EQ(draft["is_reference"], true);
  EXPECT_NEAR(draft["cpu_s_per_job"].get<double>(), cpu["draft"], 1e-9);
  EXPECT_NEAR(draft["max_delta_phi_se"].get<double>(), err["draft"], 1e-12);
  EXPECT_TRUE(finite_number(study["calibration"]["frictional"]["ns_per_particle_step"])) << study.dump();

  const Reply csv = api.get("/api/sweeps/" + std::to_string(id) + "/study.csv");
  ASSERT_EQ(csv.status, 200) << csv.describe();
  const auto rows = parse_csv(csv.body);
  ASSERT_EQ(rows.size(), 8u) << csv.body;
  EXPECT_EQ(rows[0][0], "reference");
}

TEST_F(Study, BadStudiesWriteNothingAndOrdinarySweepsAreNoStudy) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  Json bad = tiny_study();
  bad["study"]["knobs"]["dt"] = {0.02, 0.07};  // above the stability bound with friction
  Reply r = api.post("/api/sweeps", bad);
  EXPECT_EQ(r.status, 400) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "study.knobs.dt[1]") << r.describe();
  bad = tiny_study();
  bad["study"]["knobs"]["phi_ini"] = {0.8};
  r = api.post("/api/sweeps", bad);
  EXPECT_EQ(r.json.value("field", ""), "study.knobs.phi_ini") << r.describe();
  EXPECT_EQ(api.get_ok("/api/sweeps")["sweeps"].size(), 0u);

  const Json plain = submit(api, {{"name", "plain"}, {"preset", "draft"}, {"params", tiny_params()}});
  r = api.get("/api/sweeps/" + std::to_string(plain["id"].get<long long>()) + "/study");
  EXPECT_EQ(r.status, 404) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "id") << r.describe();
  EXPECT_EQ(api.get("/api/sweeps/999/study").status, 404);
}

// Before a sweep has results of its own its ETA is its jobs × the preset's measured seconds per
// job (GET /api/presets) ÷ the workers; with a cost-relevant override, the cost model's.
TEST_F(Study, EtaUsesThePresetsMeasuredCostUntilTheSweepHasItsOwn) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const Json presets = api.get_ok("/api/presets")["presets"];
  double draft_s = 0;
  for (const Json& p : presets) {
    ASSERT_TRUE(finite_number(p["seconds_per_job"])) << p.dump();
    ASSERT_TRUE(finite_number(p["measured_error"])) << p.dump();
    EXPECT_FALSE(p.value("error_basis", "").empty()) << p.dump();
    if (p["name"] == "draft") draft_s = p["seconds_per_job"];
  }
  ASSERT_GT(draft_s, 0);
  const Json a = submit(api, {{"name", "draft"}, {"preset", "draft"}, {"gamma", {1e-3, 1e-2, 1e-1}}, {"mu", {0.5}}});
  EXPECT_EQ(a["estimate_measured"], true) << a.dump();
  EXPECT_NEAR(a["estimated_cpu_s"].get<double>(), 3 * draft_s, 1e-9) << a.dump();
  const Json s = sweep(api, a["id"]);
  EXPECT_EQ(s["eta_basis"], "preset cost") << s.dump();
  EXPECT_NEAR(s["eta_s"].get<double>(), 3 * draft_s, 1e-9) << s.dump();  // no worker seen: one
  EXPECT_NEAR(s["estimated_job_s"].get<double>(), draft_s, 1e-9) << s.dump();

  const Json b = submit(api, {{"name", "override"}, {"preset", "draft"}, {"params", tiny_params()}});
  EXPECT_EQ(b["estimate_measured"], false) << b.dump();
  EXPECT_EQ(sweep(api, b["id"])["eta_basis"], "cost model");
}

// A study's jobs differ in cost (here the draft preset's measured 0.7 s against the model's
// ~0.1 s for the tiny runs): the ETA is the sum of the jobs' own estimates, not the job count times a
// mean. No worker has been seen, so one is assumed; the longest job is below the sum.
TEST_F(Study, EtaWeighsEachJobByItsOwnEstimate) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const Json answer = submit(api, tiny_study());
  const long long id = answer["id"];
  const Json jobs = api.get_ok("/api/sweeps/" + std::to_string(id) + "/jobs")["jobs"];
  ASSERT_EQ(jobs.size(), 5u) << jobs.dump();
  double sum = 0, smallest = 1e300, largest = 0;
  for (const Json& j : jobs) {
    ASSERT_TRUE(finite_number(j["estimated_s"])) << j.dump();
    const double e = j["estimated_s"];
    sum += e;
    smallest = std::min(smallest, e);
    largest = std::max(largest, e);
  }
  EXPECT_GT(largest, 3 * smallest) << "the test needs jobs of different costs";
  EXPECT_NEAR(answer["estimated_cpu_s"].get<double>(), sum, 1e-9 * sum);
  const Json s = sweep(api, id);
  ASSERT_TRUE(finite_number(s["eta_s"])) << s.dump();
  EXPECT_NEAR(s["eta_s"].get<double>(), sum, 1e-9 * sum) << s.dump();
  EXPECT_EQ(s["eta_basis"], "cost model") << s.dump();

  // A worker takes the first job — the longest (jobs are queued longest first) — and is half
  // way through it: what is left is the other four jobs' estimates and half of its own. A
  // mean over jobs would count 4.5 × the mean estimate instead.
  const std::string version = api.get_ok("/api/health")["engine"].at("version");
  const Json claimed = api.post_ok("/api/worker/claim", {{"worker_id", "w"}, {"host", "h"}, {"engine_version", version}});
  const long long first = claimed["job"]["id"];
  const double first_s = job(api, first)["estimated_s"];
  EXPECT_EQ(first_s, largest) << "the longest job is claimed first";
  api.post_ok("/api/worker/jobs/" + std::to_string(first) + "/heartbeat",
              {{"worker_id", "w"}, {"attempt", claimed["job"]["attempt"]},
               {"progress", {{"phase", "shear"}, {"cycle", 1}, {"cycles_total", 5}, {"fraction", 0.5}, {"phi", 0.8}}}});
  const double left = sum - first_s + 0.5 * first_s;
  const Json s2 = sweep(api, id);
  ASSERT_TRUE(finite_number(s2["eta_s"])) << s2.dump();
  EXPECT_NEAR(s2["eta_s"].get<double>(), left, 1e-9 * left) << s2.dump();  // one worker seen
  EXPECT_GT(std::fabs(4.5 * sum / 5 - left), 0.05 * left) << "the test must tell the two apart";
}

}  // namespace
}  // namespace svc
