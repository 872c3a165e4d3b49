// Campaigns through the real service (issue 14; API.md "Campaigns"): the paper's grid expanded
// server-side, the dry run that writes nothing, reuse on re-submit and on growing it, bad
// requests named by field, and the report of a tiny campaign run by real workers.
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

class Campaign : public ServiceTest {};

// A tiny campaign: 2 pressures × 2 μ × 3 γ on tiny runs.
Json tiny_campaign(int seeds) {
  return {{"kind", "paper"},
          {"name", "tiny campaign"},
          {"preset", "draft"},
          {"params", tiny_params()},
          {"seeds", seeds},
          {"parts", {{{"figure", "2"}, {"pressure", {2e-3, 2e-4}}, {"mu", {0.01, 1}}, {"gamma", {1e-3, 1e-2, 1e-1}}}}}};
}

int sweep_count(Api& api) { return static_cast<int>(api.get_ok("/api/sweeps")["sweeps"].size()); }

TEST_F(Campaign, ThePapersGridExpandsToItsJobsAndADryRunWritesNothing) {
  Server& server = start_server();
  Api& api = server.api();
  const Json dry = api.post_ok("/api/campaigns", {{"kind", "paper"}, {"dry_run", true}}, 200);
  // Figs. 2–3: 2 pressures × 7 μ × (19 γ and the unsheared control); Fig. 4: μ = 1 at 2e-5
  // (2e-4 and 2e-3 are in Figs. 2–3).
  EXPECT_EQ(dry["jobs"], (2 * 7 * 20 + 20) * 3) << dry.dump();
  EXPECT_EQ(dry["reused"], 0);
  EXPECT_EQ(dry["to_run"], dry["jobs"]);
  EXPECT_EQ(dry["dry_run"], true);
  EXPECT_FALSE(dry.contains("id"));
  ASSERT_TRUE(finite_number(dry["estimated_cpu_s"]));
  EXPECT_GT(dry["estimated_cpu_s"].get<double>(), 1000.0) << "the paper preset is minutes a job";
  ASSERT_TRUE(finite_number(dry["estimated_wall_s"]));
  EXPECT_LE(dry["estimated_wall_s"].get<double>(), dry["estimated_cpu_s"].get<double>());
  EXPECT_EQ(sweep_count(api), 0) << "a dry run creates no sweep";
  EXPECT_EQ(dry["estimate_scale"], 1.0) << "no result computed here yet: the cost model as it is";
  EXPECT_TRUE(api.get_ok("/api/campaigns")["campaigns"].empty());
}

TEST_F(Campaign, LogAxesGiveShortDecimalsThatALaterListReuses) {
  Server& server = start_server({.workers = 2});
  Api& api = server.api();
  Json body = tiny_campaign(1);
  body["parts"][0]["gamma"] = {{"log", {1e-5, 1, 6}}};
  body["parts"][0]["mu"] = {1};
  body["parts"][0]["pressure"] = {2e-3};
  const Json first = api.post_ok("/api/campaigns", body, 201);
  const Json def = api.get_ok("/api/campaigns/" + std::to_string(first["id"].get<long long>()))["spec"]["campaign"];
  EXPECT_EQ(def["parts"][0]["gamma"], Json({1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0})) << def.dump();
  wait_sweep_state(api, first["id"], "done", 120s);
  body["parts"][0]["gamma"] = {1e-4};
  const Json again = api.post_ok("/api/campaigns", body, 201);
  EXPECT_EQ(again["jobs"], 1);
  EXPECT_EQ(again["reused"], 1) << "[1e-4] must find the job the log axis made";
}

TEST_F(Campaign, ResubmittingReusesAndGrowingRunsOnlyWhatIsMissing) {
  Server& server = start_server({.workers = 2});
  Api& api = server.api();
  const Json first = api.post_ok("/api/campaigns", tiny_campaign(2), 201);
  EXPECT_EQ(first["jobs"], 24);
  EXPECT_EQ(first["reused"], 0);
  EXPECT_EQ(first["url"], "/api/campaigns/" + std::to_string(first["id"].get<long long>()));
  wait_sweep_state(api, first["id"], "done", 120s);

  const Json same = api.post_ok("/api/campaigns", {{"dry_run", true}, {"kind", "paper"}, {"name", "again"},
                                                   {"preset", "draft"}, {"params", tiny_params()}, {"seeds", 2},
                                                   {"parts", tiny_campaign(2)["parts"]}}, 200);
  EXPECT_EQ(same["reused"], 24) << same.dump();
  EXPECT_EQ(same["to_run"], 0);
  EXPECT_EQ(same["estimated_cpu_s"], 0.0);

  // The preview of growing it: the cost model scaled by what the 24 results took here.
  Json grow_body = tiny_campaign(3);
  grow_body["dry_run"] = true;
  const Json preview = api.post_ok("/api/campaigns", grow_body, 200);
  const double scale = preview["estimate_scale"].get<double>();
  EXPECT_NE(preview["estimate_basis"].get<std::string>().find("scaled"), std::string::npos) << preview.dump();
  const double per_job = job(api, sweep_jobs(api, first["id"])[0]["id"])["estimated_s"].get<double>();
  EXPECT_NEAR(preview["estimated_cpu_s"].get<double>(), 12 * per_job * scale, 1e-9 * 12 * per_job * scale) << preview.dump();
  EXPECT_GT(scale, 0);

  const Json grown = api.post_ok("/api/campaigns", tiny_campaign(3), 201);  // one more seed
  EXPECT_EQ(grown["jobs"], 36);
  EXPECT_EQ(grown["reused"], 24) << grown.dump();
  EXPECT_EQ(grown["to_run"], 12);
  const Json done = wait_sweep_state(api, grown["id"], "done", 120s);
  EXPECT_EQ(done["reused"], 24);
  // 36 distinct identities stored, no duplicates: the second campaign computed 12.
  EXPECT_EQ(results(api, "").size(), 36u);
  EXPECT_EQ(api.get_ok("/api/campaigns")["campaigns"].size(), 2u);
}

// The estimates are for the development machine: before a sweep has results of its own, its ETA
// is scaled by how the server's recent results compared with theirs (wall over estimate).
TEST_F(Campaign, EtaBeforeOwnResultsIsScaledByTheServersRecentResults) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const Json first = api.post_ok("/api/campaigns", tiny_campaign(1), 201);
  Child& w = start_worker(server, "once", {"--exit-when-idle"});
  wait_sweep_state(api, first["id"], "done", 120s);
  w.wait(10s);
  double wall = 0, est = 0;
  for (const Json& j : sweep_jobs(api, first["id"])) {
    const Json full = job(api, j["id"]);
    wall += full["provenance"]["wall_time_s"].get<double>();
    est += full["estimated_s"].get<double>();
  }
  const Json second = api.post_ok("/api/campaigns", tiny_campaign(2), 201);  // 12 new jobs, none run
  const Json s = api.get_ok("/api/campaigns/" + std::to_string(second["id"].get<long long>()));
  EXPECT_EQ(s["eta_basis"], "recent results") << s.dump();
  const double left = 12 * (est / 12);  // the new jobs' estimates (the same parameters)
  EXPECT_NEAR(s["eta_s"].get<double>(), left * wall / est, 1e-6 * left * wall / est) << s.dump();
}

TEST_F(Campaign, BadRequestsNameTheirFieldAndWriteNothing) {
  Server& server = start_server();
  Api& api = server.api();
  const auto expect_field = [&](const Json& body, const std::string& field) {
    const Reply r = api.post("/api/campaigns", body);
    EXPECT_EQ(r.status, 400) << body.dump() << " → " << r.describe();
    ASSERT_TRUE(r.is_json()) << r.describe();
    EXPECT_EQ(r.json["field"], field) << body.dump() << " → " << r.describe();
  };
  expect_field({{"name", "no kind"}}, "kind");
  expect_field({{"kind", "figure2"}}, "kind");
  expect_field({{"kind", "paper"}, {"seeds", 0}}, "seeds");
  expect_field({{"kind", "paper"}, {"seeds", {1, 2}}}, "seeds");
  expect_field({{"kind", "paper"}, {"preset", "fast"}}, "preset");
  expect_field({{"kind", "paper"}, {"params", {{"n", 30}}}}, "params.n");
  expect_field({{"kind", "paper"}, {"params", {{"mu", 0.1}}}}, "params.mu");
  expect_field({{"kind", "paper"}, {"colour", "red"}}, "colour");
  expect_field({{"kind", "paper"}, {"dry_run", "yes"}}, "dry_run");
  expect_field({{"kind", "paper"}, {"parts", Json::array()}}, "parts");
  Json bad_gamma = tiny_campaign(3);
  bad_gamma["parts"].push_back({{"pressure", {2e-4}}, {"mu", {1}}, {"gamma", {1e-3, 2.0}}});
  expect_field(bad_gamma, "parts[1].gamma[1]");
  Json no_mu = tiny_campaign(3);
  no_mu["parts"][0].erase("mu");
  expect_field(no_mu, "parts[0].mu");
  Json top_gamma = tiny_campaign(3);
  top_gamma["gamma"] = {{"log", {0, 1, 3}}};
  expect_field(top_gamma, "gamma.log");
  EXPECT_EQ(sweep_count(api), 0);
  EXPECT_EQ(api.get("/api/campaigns/1").status, 404);
  // An ordinary sweep is no campaign.
  const Json plain = submit(api, {{"name", "plain"}, {"preset", "draft"}, {"params", tiny_params()}});
  const Reply r = api.get("/api/campaigns/" + std::to_string(plain["id"].get<long long>()) + "/report");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.json["field"], "id");
}

TEST_F(Campaign, TheReportChecksEveryClaimOnTheStoredResults) {
  Server& server = start_server({.workers = 2});
  Api& api = server.api();
  const Json created = api.post_ok("/api/campaigns", tiny_campaign(3), 201);
  const long long id = created["id"];
  wait_sweep_state(api, id, "done", 120s);
  const Json report = api.get_ok("/api/campaigns/" + std::to_string(id) + "/report");
  ASSERT_EQ(report["claims"].size(), 10u) << report.dump();
  std::set<std::string> verdicts{"holds", "fails", "not enough data"};
  for (const Json& c : report["claims"]) EXPECT_TRUE(verdicts.count(c["verdict"].get<std::string>())) << c.dump();
  // Claim 7 needs μ = 1 at two pressures a decade apart and G′ at small strains: with
  // γ ≥ 1e-3 only there is no plateau, so not enough data.
  EXPECT_EQ(report["claims"][6]["verdict"], "not enough data") << report["claims"][6].dump();
  ASSERT_EQ(report["points"].size(), 12u);
  // Each point is the mean of its three stored results, its error the between-seed one.
  const std::vector<Json> rows = results(api, "sweep=" + std::to_string(id));
  ASSERT_EQ(rows.size(), 36u);
  const Json& p0 = report["points"][0];
  std::vector<double> v;
  for (const Json& r : rows)
    if (r["pressure"] == p0["pressure"] && r["mu"] == p0["mu"] && r["gamma"] == p0["gamma"])
      v.push_back(r["delta_phi"].get<double>());
  ASSERT_EQ(v.size(), 3u);
  const double mean = (v[0] + v[1] + v[2]) / 3;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  EXPECT_NEAR(p0["delta_phi"].get<double>(), mean, 1e-12 + 1e-9 * std::fabs(mean));
  EXPECT_NEAR(p0["delta_phi_se"].get<double>(), std::sqrt(ss / 2 / 3), 1e-12);
  EXPECT_EQ(report["fidelity"]["n"], 64);
  EXPECT_EQ(report["fidelity"]["seeds"], 3);
  EXPECT_EQ(report["fidelity"]["relax_friction"], 1);
  EXPECT_EQ(report["cost"]["results"], 36);
  EXPECT_GT(report["cost"]["cpu_s"].get<double>(), 0);
  ASSERT_TRUE(report["snapshot_job_id"].is_number()) << report.dump();
  EXPECT_EQ(api.get("/api/jobs/" + std::to_string(report["snapshot_job_id"].get<long long>()) + "/snapshot").status, 200);
  // φ0 read as the unsheared run's: a control part at γ0,eff = 0, and each δφ less the control's
  // of the same P̂, μ and seed (the same packing up to the shear).
  Json with_controls = tiny_campaign(3);
  with_controls["parts"].push_back({{"figure", "control"}, {"pressure", {2e-3, 2e-4}}, {"mu", {0.01, 1}}, {"gamma", {0}}});
  const Json grown = api.post_ok("/api/campaigns", with_controls, 201);
  EXPECT_EQ(grown["to_run"], 12);
  wait_sweep_state(api, grown["id"], "done", 120s);
  const std::string grown_report = "/api/campaigns/" + std::to_string(grown["id"].get<long long>()) + "/report";
  const Json relaxed = api.get_ok(grown_report);
  EXPECT_EQ(relaxed["points"].size(), 12u) << "controls are no points of the grid";
  EXPECT_EQ(relaxed["phi0_reading"]["phi0"], "relaxed");
  EXPECT_EQ(relaxed["phi0_reading"]["controls"].size(), 4u);
  const Json unsheared = api.get_ok(grown_report + "?phi0=unsheared");
  EXPECT_EQ(unsheared["phi0_reading"]["results_without_control"], 0);
  ASSERT_EQ(unsheared["points"].size(), 12u);
  std::map<long long, double> control;  // seed → δφ at γ = 0, for p0's P̂ and μ
  for (const Json& r : results(api, "sweep=" + std::to_string(grown["id"].get<long long>())))
    if (r["gamma"] == 0.0 && r["pressure"] == p0["pressure"] && r["mu"] == p0["mu"]) control[r["seed"]] = r["delta_phi"];
  ASSERT_EQ(control.size(), 3u);
  double shifted = 0;
  for (const Json& r : rows)
    if (r["pressure"] == p0["pressure"] && r["mu"] == p0["mu"] && r["gamma"] == p0["gamma"])
      shifted += (r["delta_phi"].get<double>() - control.at(r["seed"])) / 3;
  EXPECT_NEAR(unsheared["points"][0]["delta_phi"].get<double>(), shifted, 1e-12) << unsheared["points"][0].dump();
  const Reply bad = api.get(grown_report + "?phi0=mean");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json["field"], "phi0");

  // The same stored results give the same report, byte for byte.
  EXPECT_EQ(api.get("/api/campaigns/" + std::to_string(id) + "/report").body,
            api.get("/api/campaigns/" + std::to_string(id) + "/report").body);
}

// The φ_ini dependence (issue 29; API.md "Campaigns"): a report puts beside its campaign every
// stored campaign alike but for φ_ini, sorted by φ_ini, with each (P̂, μ)'s δφ_max as that
// campaign's own report has it and φ0 as the mean over seeds of the stored φ0; a campaign on
// another grid is no sibling.
TEST_F(Campaign, TheReportPutsCampaignsAlikeButForPhiIniSideBySide) {
  Server& server = start_server({.workers = 2});
  Api& api = server.api();
  const Json made_a = api.post_ok("/api/campaigns", tiny_campaign(2), 201);
  Json body_b = tiny_campaign(2);
  body_b["params"]["phi_ini"] = 0.8;
  const Json made_b = api.post_ok("/api/campaigns", body_b, 201);
  Json body_c = body_b;  // another grid: its jobs are B's, but it is no sibling of A or B
  body_c["parts"][0]["mu"] = {1};
  const Json made_c = api.post_ok("/api/campaigns", body_c, 201);
  const long long a = made_a["id"], b = made_b["id"], c = made_c["id"];
  for (long long id : {a, b, c}) wait_sweep_state(api, id, "done", 120s);
  const auto report = [&](long long id) { return api.get_ok("/api/campaigns/" + std::to_string(id) + "/report"); };
  const Json ra = report(a), rb = report(b), rc = report(c);

  const Json& dep = ra["phi_ini_dependence"];
  ASSERT_EQ(dep["campaigns"].size(), 2u) << dep.dump();
  EXPECT_EQ(dep["campaigns"][0], Json({{"id", b}, {"phi_ini", 0.8}}));
  EXPECT_EQ(dep["campaigns"][1], Json({{"id", a}, {"phi_ini", 0.82}}));
  EXPECT_EQ(rb["phi_ini_dependence"], dep) << "B's report sees the same pair";
  ASSERT_EQ(rc["phi_ini_dependence"]["campaigns"].size(), 1u) << rc["phi_ini_dependence"].dump();
  EXPECT_EQ(rc["phi_ini_dependence"]["campaigns"][0]["id"], c);

  ASSERT_EQ(dep["curves"].size(), 4u) << "2 pressures x 2 mu";
  for (const Json& curve : dep["curves"]) {
    ASSERT_EQ(curve["points"].size(), 2u) << curve.dump();
    for (const Json& point : curve["points"]) {
      const long long id = point["campaign_id"];
      const Json& own = id == a ? ra : rb;
      EXPECT_EQ(point["phi_ini"], id == a ? 0.82 : 0.8);
      // δφ_max as the campaign's own report has it.
      bool found = false;
      for (const Json& m : own["delta_phi_max"])
        if (m["pressure"] == curve["pressure"] && m["mu"] == curve["mu"]) {
          found = true;
          EXPECT_EQ(point["delta_phi_max"], m["delta_phi"]);
          EXPECT_EQ(point["delta_phi_max_se"], m["delta_phi_se"]);
          EXPECT_EQ(point["gamma"], m["gamma"]);
        }
      EXPECT_TRUE(found) << point.dump();
      // φ0: each seed's stored φ0 (the same for every γ of a seed), averaged over the seeds.
      std::map<long long, double> phi0;
      for (const Json& r : results(api, "sweep=" + std::to_string(id)))
        if (r["pressure"] == curve["pressure"] && r["mu"] == curve["mu"]) {
          const auto [it, fresh] = phi0.try_emplace(r["seed"].get<long long>(), r["phi0"].get<double>());
          EXPECT_EQ(it->second, r["phi0"].get<double>()) << "one packing per seed";
        }
      ASSERT_EQ(phi0.size(), 2u);
      const double mean = (phi0.begin()->second + phi0.rbegin()->second) / 2;
      EXPECT_NEAR(point["phi0"].get<double>(), mean, 1e-15);
      EXPECT_NEAR(point["phi0_se"].get<double>(), std::fabs(phi0.begin()->second - phi0.rbegin()->second) / 2, 1e-15);
      EXPECT_EQ(point["phi0_seeds"], 2);
    }
  }
}

}  // namespace
}  // namespace svc
