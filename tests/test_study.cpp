// The accuracy–cost study (issue 7) without processes: the study's expansion into jobs
// (server/study_spec.cpp through parse_sweep), the error computation (server/study_analysis.cpp)
// on rows with known numbers, and the preset table with its measured costs (presets.cpp,
// cost_model.cpp). The study through the real service on tiny runs: tests/service/test_study.cpp.
#include <cmath>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dilatancy/cost_model.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "engine_json.hpp"
#include "study_analysis.hpp"
#include "sweep_spec.hpp"

namespace dilatancy::service {
namespace {

using Json = nlohmann::json;

Json tiny_study() {
  return Json::parse(R"({"name": "s", "preset": "draft",
    "params": {"n": 40, "frequency": 1e-2, "transient_cycles": 1, "measured_cycles": 2},
    "pressure": [2e-4], "gamma": [1e-3, 1e-1], "mu": [1, 0.01],
    "study": {"knobs": {"dt": [0.01, 0.05], "n": [20, 40], "seeds": [1, 3]},
              "presets": ["draft", "standard"]}})");
}

std::string field_of(const Json& body) {
  try {
    parse_sweep(body);
  } catch (const InvalidParameter& e) {
    return e.field();
  }
  return "(accepted)";
}

TEST(StudyExpansion, EveryPointOnceAndTheBaseShared) {
  const SweepSpec spec = parse_sweep(tiny_study());
  // Per reference point: dt 0.01, dt 0.05 = the base, n 20, n 40 = the base, seeds 1 = the
  // base, 2, 3, presets draft and standard: 7 distinct jobs. Four reference points (2 γ × 2 μ).
  EXPECT_EQ(spec.jobs.size(), 4u * 7u);
  // Tags: dt 2 + n 2 + seeds (1 + 3) + presets 2 = 10 per reference point.
  ASSERT_EQ(spec.study.size(), 4u * 10u);
  std::map<std::tuple<int, std::string, double, std::string>, int> points;
  for (const StudyTag& t : spec.study) {
    ASSERT_LT(t.job, spec.jobs.size());
    const NewJob& job = spec.jobs[t.job];
    const ProtocolParams p = json::protocol_params_from_json(Json::parse(job.params_json));
    ++points[{t.reference, t.knob, t.value.value_or(-1), t.preset}];
    if (t.knob == "dt") {
      EXPECT_EQ(p.dt, *t.value);
    } else if (t.knob == "n") {
      EXPECT_EQ(p.n, *t.value);
    } else if (t.knob == "seeds") {
      EXPECT_LE(p.seed, *t.value);
    }
    if (t.knob == "preset") {
      EXPECT_FALSE(t.value.has_value());
      EXPECT_EQ(p.n, preset_params(t.preset).n) << t.preset;  // the preset's own settings
    } else {
      EXPECT_EQ(p.frequency, 1e-2);  // the base
    }
    // The reference point's axes: μ outer, γ inner, as in an ordinary sweep.
    EXPECT_EQ(job.mu, t.reference < 2 ? 1.0 : 0.01);
    EXPECT_EQ(job.gamma, t.reference % 2 == 0 ? 1e-3 : 1e-1);
  }
  EXPECT_EQ((points[{0, "seeds", 3, ""}]), 3);  // seeds 1, 2, 3
  EXPECT_EQ((points[{3, "preset", -1, "standard"}]), 1);
  // The longest jobs come first (standard: N = 2000) and the estimate adds up the model.
  EXPECT_EQ(json::protocol_params_from_json(Json::parse(spec.jobs.front().params_json)).n, 2000);
  double sum = 0;
  for (const NewJob& j : spec.jobs) sum += estimate_cost(json::protocol_params_from_json(Json::parse(j.params_json))).seconds;
  EXPECT_NEAR(spec.estimated_seconds, sum, 1e-9 * sum);
}

TEST(StudyExpansion, BadStudiesNameTheirField) {
  Json b = tiny_study();
  b["study"]["knobs"]["dt"] = {0.01, 0.06};  // above the stability bound with friction (0.054)
  EXPECT_EQ(field_of(b), "study.knobs.dt[1]");
  b = tiny_study();
  b["study"]["knobs"]["skin"] = {0.1};
  EXPECT_EQ(field_of(b), "study.knobs.skin");
  b = tiny_study();
  b["study"]["knobs"]["n"] = {20, 42};  // not a multiple of 4
  EXPECT_EQ(field_of(b), "study.knobs.n[1]");
  b = tiny_study();
  b["study"]["knobs"]["n"] = {20, 20};
  EXPECT_EQ(field_of(b), "study.knobs.n");
  b = tiny_study();
  b["study"]["knobs"]["seeds"] = {0};
  EXPECT_EQ(field_of(b), "study.knobs.seeds[0]");
  b = tiny_study();
  b["study"]["presets"] = {"draft", "nope"};
  EXPECT_EQ(field_of(b), "preset");
  b = tiny_study();
  b["study"]["reference_preset"] = "paper";  // not among the study's presets
  EXPECT_EQ(field_of(b), "study.reference_preset");
  b = tiny_study();
  b["study"]["knobs"] = Json::object();
  EXPECT_EQ(field_of(b), "study.knobs");
  b = tiny_study();
  b["study"]["extra"] = 1;
  EXPECT_EQ(field_of(b), "study.extra");
  b = tiny_study();
  b["seeds"] = 2;
  EXPECT_EQ(field_of(b), "seeds");
  b = tiny_study();
  b["study"]["knobs"]["frequency"] = {{"log", {1e-2, 1e-3, 3}}};  // axes as in a sweep
  EXPECT_EQ(field_of(b), "(accepted)");
  EXPECT_EQ(parse_sweep(b).study.size(), 4u * 13u);
}

StudyRow row(int reference, const std::string& knob, std::optional<double> value, double dphi, double err,
             double cpu, Id job, const std::string& preset = "", long long seed = 1) {
  StudyRow r;
  r.reference = reference;
  r.knob = knob;
  r.value = value;
  r.preset = preset;
  r.job_id = job;
  r.state = JobState::done;
  ProtocolParams p;
  p.n = 100;
  p.seed = seed;
  r.params_json = json::to_json(p).dump();
  r.pressure = 2e-4;
  r.gamma = 1e-3;
  r.mu = 1;
  r.seed = seed;
  r.delta_phi = dphi;
  r.delta_phi_err = err;
  r.cpu_time_s = cpu;
  r.wall_time_s = 2 * cpu;
  return r;
}

const Json& point(const Json& a, const std::string& knob, double value) {
  for (const Json& p : a["points"])
    if (p["knob"] == knob && p["value"] == value) return p;
  throw std::runtime_error("no point " + knob);
}

TEST(StudyAnalysis, ErrorsAgainstEachKnobsAccurateEnd) {
  const std::vector<StudyRow> rows{
      row(0, "dt", 0.01, 0.010, 0.003, 5, 1),   // the accurate end: smallest dt
      row(0, "dt", 0.05, 0.002, 0.004, 1, 2),   // |Δ| = 0.008 against sqrt(3² + 4²) = 5e-3
      row(0, "n", 400, 0.020, 0.001, 4, 3),     // the accurate end: largest n
      row(0, "n", 100, 0.002, 0.004, 1, 2),     // |Δ| = 0.018 against sqrt(1 + 16) e-3: significant
      row(0, "seeds", 1, 0.002, 0.004, 1, 2),   // one run: its own error
      row(0, "seeds", 3, 0.002, 0.004, 1, 2, "", 1),
      row(0, "seeds", 3, 0.004, 0.004, 1, 4, "", 2),
      row(0, "seeds", 3, 0.009, 0.004, 1, 5, "", 3),  // mean 0.005, sd 0.0036056, se 0.0020817
      row(0, "preset", std::nullopt, 0.011, 0.002, 60, 6, "paper"),
      row(0, "preset", std::nullopt, 0.001, 0.003, 2, 7, "draft"),
  };
  const Json a = analyse_study(rows, Json::parse(R"({"presets": ["draft", "paper"]})"));
  EXPECT_EQ(a["jobs"], 7);
  EXPECT_EQ(a["complete"], true);
  EXPECT_EQ(a["reference_preset"], "paper");
  const Json& end = point(a, "dt", 0.01);
  EXPECT_TRUE(end["is_reference"].get<bool>());
  EXPECT_TRUE(end["error"].is_null());
  const Json& dt = point(a, "dt", 0.05);
  EXPECT_FALSE(dt["is_reference"].get<bool>());
  EXPECT_NEAR(dt["error"].get<double>(), 0.008, 1e-15);
  EXPECT_NEAR(dt["combined_se"].get<double>(), 0.005, 1e-15);
  EXPECT_NEAR(dt["z"].get<double>(), 1.6, 1e-12);
  EXPECT_EQ(dt["significant"], false);
  EXPECT_EQ(dt["cpu_s"], 1.0);
  EXPECT_EQ(dt["wall_s"], 2.0);
  const Json& n = point(a, "n", 100);
  EXPECT_NEAR(n["error"].get<double>(), 0.018, 1e-15);
  EXPECT_NEAR(n["combined_se"].get<double>(), std::sqrt(17.0) * 1e-3, 1e-15);
  EXPECT_EQ(n["significant"], true);
  EXPECT_TRUE(point(a, "n", 400)["is_reference"].get<bool>());
  // Seeds: the largest count is the reference; the mean and the standard error between seeds.
  const Json& s3 = point(a, "seeds", 3);
  EXPECT_TRUE(s3["is_reference"].get<bool>());
  EXPECT_NEAR(s3["delta_phi"].get<double>(), 0.005, 1e-15);
  EXPECT_NEAR(s3["delta_phi_se"].get<double>(), std::sqrt(13.0 / 3.0) * 1e-3, 1e-12);
  EXPECT_EQ(s3["cpu_s"], 3.0);  // the cost of the point: all three runs
  const Json& s1 = point(a, "seeds", 1);
  EXPECT_NEAR(s1["error"].get<double>(), 0.003, 1e-15);
  EXPECT_NEAR(s1["combined_se"].get<double>(), std::sqrt(16.0 + 13.0 / 3.0) * 1e-3, 1e-12);
  // Presets: against the reference preset; the reference preset's own figure its error.
  ASSERT_EQ(a["presets"].size(), 2u);
  for (const Json& p : a["presets"]) {
    if (p["name"] == "draft") {
      EXPECT_NEAR(p["error"].get<double>(), 0.010, 1e-15);
      EXPECT_NEAR(p["combined_se"].get<double>(), std::sqrt(13.0) * 1e-3, 1e-15);
      EXPECT_EQ(p["significant"], true);
      EXPECT_EQ(p["cpu_s_per_job"], 2.0);
      EXPECT_EQ(p["is_reference"], false);
    } else {
      EXPECT_EQ(p["is_reference"], true);
      EXPECT_TRUE(p["error"].is_null());
      EXPECT_EQ(p["max_delta_phi_se"], 0.002);
      EXPECT_EQ(p["cpu_s_per_job"], 60.0);
    }
  }
  // The calibration: CPU ns per estimated particle-step, the median over distinct jobs.
  ProtocolParams p;
  p.n = 100;
  const double ps = model_cost(p).particle_steps;
  EXPECT_NEAR(a["calibration"]["frictional"]["ns_per_particle_step"].get<double>(), 2.0 / ps * 1e9, 1e-9);
  EXPECT_EQ(a["calibration"]["frictional"]["jobs"], 7);
  EXPECT_NEAR(a["calibration"]["frictional"]["weighted_ns_per_particle_step"].get<double>(),
              (5 + 1 + 4 + 1 + 1 + 60 + 2) / (7 * ps) * 1e9, 1e-9);
  EXPECT_TRUE(a["calibration"]["frictionless"].is_null());
  // The CSV: a header and one line a point.
  const std::string csv = study_csv(a);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + static_cast<long>(a["points"].size()));
  EXPECT_EQ(csv.rfind("reference,pressure,gamma,mu,knob,value,preset,", 0), 0u);
}

TEST(StudyAnalysis, UnfinishedPointsHaveNoError) {
  std::vector<StudyRow> rows{row(0, "dt", 0.01, 0.01, 0.003, 5, 1), row(0, "dt", 0.05, 0.002, 0.004, 1, 2)};
  rows[0].state = JobState::running;
  rows[0].delta_phi.reset();
  const Json a = analyse_study(rows, Json::object());
  EXPECT_EQ(a["complete"], false);
  EXPECT_EQ(a["jobs_finished"], 1);
  EXPECT_TRUE(point(a, "dt", 0.05)["error"].is_null());
  EXPECT_TRUE(point(a, "dt", 0.01)["delta_phi"].is_null());
  EXPECT_TRUE(a["reference_preset"].is_null());
}

// The preset table: every preset measured by the study, and its measured cost is what
// estimate_cost answers for a job with the preset's settings (at any P̂, γ, μ > 0).
TEST(PresetTable, MeasuredCostsWinForThePresetsSettings) {
  std::set<std::string> names;
  for (const Preset& preset : presets()) {
    names.insert(preset.name);
    EXPECT_GT(preset.seconds_per_job, 0) << preset.name;
    EXPECT_TRUE(std::isfinite(preset.measured_error) && preset.measured_error > 0) << preset.name;
    EXPECT_STRNE(preset.error_basis, "") << preset.name;
    ProtocolParams p = preset_params(preset.name);
    p.pressure = 2e-5;
    p.gamma = 0.05;
    p.mu = 0.3;
    p.seed = 7;
    const CostEstimate c = estimate_cost(p);
    EXPECT_TRUE(c.measured) << preset.name;
    EXPECT_EQ(c.seconds, preset.seconds_per_job) << preset.name;
    EXPECT_EQ(c.steps, model_cost(p).steps) << preset.name;
    p.n += 4;  // another cost-relevant parameter: the model
    EXPECT_FALSE(estimate_cost(p).measured) << preset.name;
    p = preset_params(preset.name);
    p.mu = 0;  // measured with friction; frictionless runs are cheaper
    EXPECT_FALSE(estimate_cost(p).measured) << preset.name;
  }
  EXPECT_TRUE(names.count("draft") && names.count("standard") && names.count("paper"));
  // The paper's settings (section 2) stay a preset.
  const ProtocolParams paper = preset_params("paper");
  EXPECT_EQ(paper.n, 4000);
  EXPECT_EQ(paper.frequency, 1e-4);
  EXPECT_EQ(paper.dt, 0.05);
  EXPECT_EQ(paper.transient_cycles, 10);
  EXPECT_EQ(paper.measured_cycles, 10);
  // Ordered by cost: draft < standard < paper.
  EXPECT_LT(find_preset("draft")->seconds_per_job, find_preset("standard")->seconds_per_job);
  EXPECT_LT(find_preset("standard")->seconds_per_job, find_preset("paper")->seconds_per_job);
}

}  // namespace
}  // namespace dilatancy::service
