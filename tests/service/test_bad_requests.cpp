// Refused requests: status, the error's `field`, and nothing written (server/API.md). And the
// token rule: writes need the bearer token, reads are open, and a non-loopback bind without a
// token refuses to start.
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "harness.hpp"

namespace svc {
namespace {

struct Case {
  std::string what;
  std::string method;  // GET POST PATCH DELETE
  std::string path;
  std::string body;    // raw text
  int status;
  // Accepted values of the error's "field" (any one of them); empty: not checked.
  std::vector<Json> fields;
  std::string message_has = "";
};

Json valid() {
  return {{"name", "ok"}, {"preset", "draft"}, {"params", tiny_params()}};
}

std::string with(const std::string& key, const Json& value) {
  Json b = valid();
  b[key] = value;
  return b.dump();
}

std::string with_param(const std::string& key, const Json& value) {
  Json b = valid();
  b["params"][key] = value;
  return b.dump();
}

std::string without(const std::string& key) {
  Json b = valid();
  b.erase(key);
  return b.dump();
}

class BadRequests : public ServiceTest {};

TEST_F(BadRequests, RefusedAndNothingWritten) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  // One valid sweep, for the routes that need an id.
  const long long id = submit(api, valid())["id"];
  const std::string sweep_path = "/api/sweeps/" + std::to_string(id);
  const Json null = nullptr;
  // A body that is not JSON, or not an object, has no single field at fault (null); naming
  // the whole input ("body", as the engine's reader does with "json") is accepted too:
  // API.md does not say which.
  const std::vector<Json> parse_fields{null, "json", "body"};

  const std::vector<Case> cases{
      {"malformed JSON", "POST", "/api/sweeps", R"({"name": "x",)", 400, parse_fields},
      {"trailing garbage", "POST", "/api/sweeps", R"({"name": "x"} x)", 400, parse_fields},
      {"body not an object", "POST", "/api/sweeps", "[1, 2]", 400, parse_fields},
      {"empty body", "POST", "/api/sweeps", "", 400, parse_fields},
      {"duplicate key", "POST", "/api/sweeps", R"({"name": "x", "name": "y"})", 400, {"name", null, "json", "body"}},
      {"unknown top-level key", "POST", "/api/sweeps", with("colour", 1), 400, {"colour"}},
      {"missing name", "POST", "/api/sweeps", without("name"), 400, {"name"}},
      {"name wrong type", "POST", "/api/sweeps", with("name", 5), 400, {"name"}},
      {"name empty", "POST", "/api/sweeps", with("name", ""), 400, {"name"}},
      {"name too long", "POST", "/api/sweeps", with("name", std::string(201, 'a')), 400, {"name"}},
      {"pressure with a string element", "POST", "/api/sweeps", with("pressure", Json::array({2e-3, "a"})), 400, {"pressure[1]"}},
      {"pressure a string", "POST", "/api/sweeps", with("pressure", "2e-3"), 400, {"pressure"}},
      {"gamma element out of range", "POST", "/api/sweeps", with("gamma", {0.01, 3}), 400, {"gamma[1]"}},
      {"mu negative", "POST", "/api/sweeps", with("mu", {-1}), 400, {"mu[0]"}},
      {"log with a = 0", "POST", "/api/sweeps", with("gamma", {{"log", {0, 1, 3}}}), 400, {"gamma.log", "gamma.log[0]"}},
      {"range with n = 0", "POST", "/api/sweeps", with("mu", {{"linear", {0.1, 1.0, 0}}}), 400, {"mu.linear", "mu.linear[2]"}},
      {"range with n = 10001", "POST", "/api/sweeps", with("mu", {{"linear", {0.1, 1.0, 10001}}}), 400, {"mu.linear", "mu.linear[2]"}},
      {"range with two numbers", "POST", "/api/sweeps", with("mu", {{"linear", {0.1, 1.0}}}), 400, {"mu.linear"}},
      {"range with an unknown form", "POST", "/api/sweeps", with("mu", {{"geometric", {0.1, 1.0, 3}}}), 400, {"mu.geometric", "mu"}},
      {"axis empty list", "POST", "/api/sweeps", with("mu", Json::array()), 400, {"mu"}},
      {"1e999 overflows a double", "POST", "/api/sweeps",
       R"({"name": "x", "preset": "draft", "gamma": [1e999]})", 400, {"gamma[0]", null, "json", "body"}},
      {"unknown params key", "POST", "/api/sweeps", with_param("colour", 1), 400, {"params.colour"}},
      {"axis given in params", "POST", "/api/sweeps", with_param("pressure", 1e-3), 400, {"params.pressure"}},
      {"seed in params", "POST", "/api/sweeps", with_param("seed", 3), 400, {"params.seed"}},
      {"params value out of range", "POST", "/api/sweeps", with_param("n", 0), 400, {"params.n"}},
      {"params n not a multiple of 4", "POST", "/api/sweeps", with_param("n", 10), 400, {"params.n"}},
      {"params wrong type", "POST", "/api/sweeps", with_param("n", "64"), 400, {"params.n"}},
      {"params not an object", "POST", "/api/sweeps", with("params", 3), 400, {"params"}},
      // The contact law (issue 30): a choice by name, the allowed names in the refusal; Hertz's
      // own bounds, named.
      {"normal_law an unknown name", "POST", "/api/sweeps", with_param("normal_law", "hertz"), 400,
       {"params.normal_law"}, "linear_dashpot, hertz_material"},
      {"normal_law out of range", "POST", "/api/sweeps", with_param("normal_law", 2), 400, {"params.normal_law"}},
      {"hertz with the capped slip rule", "POST", "/api/sweeps",
       [] {
         Json b = valid();
         b["params"]["normal_law"] = "hertz_material";
         b["params"]["dt"] = 0.02;
         b["params"]["slip_rule"] = 1;
         return b.dump();
       }(),
       400, {"slip_rule", "params.slip_rule"}},
      {"hertz above its time-step limit at the sweep's pressure", "POST", "/api/sweeps",
       [] {
         Json b = valid();
         b["params"]["normal_law"] = "hertz_material";
         b["params"]["dt"] = 0.05;  // the linear spring's; Hertz's at P = 2e-3 is 0.043
         b["pressure"] = {2e-3};
         return b.dump();
       }(),
       400, {"dt", "params.dt"}, "Hertz"},
      {"poisson_ratio out of range", "POST", "/api/sweeps", with_param("poisson_ratio", 0.7), 400,
       {"params.poisson_ratio"}},
      {"results with an unknown law", "GET", "/api/results?normal_law=hertz", "", 400, {"normal_law"}},
      {"results with a law that is no number", "GET", "/api/results?normal_law=nan", "", 400, {"normal_law"}},
      {"seeds 0", "POST", "/api/sweeps", with("seeds", 0), 400, {"seeds"}},
      {"seeds list with a fraction", "POST", "/api/sweeps", with("seeds", {1, 2.5}), 400, {"seeds[1]"}},
      {"seeds a string", "POST", "/api/sweeps", with("seeds", "3"), 400, {"seeds"}},
      {"unknown preset", "POST", "/api/sweeps", with("preset", "nope"), 400, {"preset"}},
      {"above the cap", "POST", "/api/sweeps",
       [] {
         Json b = valid();
         b["gamma"] = {{"linear", {0.0, 1.0, 10000}}};
         b["mu"] = {{"linear", {0.0, 1.0, 11}}};
         return b.dump();
       }(),
       400, {null}, "100000"},
      {"priority not an integer", "POST", "/api/sweeps", with("priority", 1.5), 400, {"priority"}},
      {"priority a string", "POST", "/api/sweeps", with("priority", "high"), 400, {"priority"}},
      {"priority out of range", "POST", "/api/sweeps", with("priority", 2000000), 400, {"priority"}},
      {"body over 1 MiB", "POST", "/api/sweeps", with("name", std::string((1 << 20) + 100, 'a')), 413, {}},
      {"results limit 0", "GET", "/api/results?limit=0", "", 400, {"limit"}},
      {"results limit 10001", "GET", "/api/results?limit=10001", "", 400, {"limit"}},
      {"results limit not a number", "GET", "/api/results?limit=ten", "", 400, {"limit"}},
      {"results unknown parameter", "GET", "/api/results?colour=1", "", 400, {"colour"}},
      {"csv unknown parameter", "GET", "/api/results.csv?colour=1", "", 400, {"colour"}},
      {"unknown job", "GET", "/api/jobs/999999", "", 404, {}},
      {"unknown sweep", "GET", "/api/sweeps/999999", "", 404, {}},
      {"unknown route", "GET", "/api/nope", "", 404, {}},
      {"DELETE on a GET/POST route", "DELETE", "/api/sweeps", "", 405, {}},
      {"GET on a POST route", "GET", sweep_path + "/cancel", "", 405, {}},
      {"retry with none failed", "POST", sweep_path + "/retry", "{}", 409, {}},
      {"patch with a bad priority", "PATCH", sweep_path, R"({"priority": "x"})", 400, {"priority"}},
      {"patch with an unknown key", "PATCH", sweep_path, R"({"name": "y"})", 400, {"name"}},
  };

  const auto sweep_count = [&] { return api.get_ok("/api/sweeps")["sweeps"].size(); };
  const Json before_summary = sweep(api, id);
  const std::size_t count0 = sweep_count();
  ASSERT_EQ(count0, 1u);

  for (const Case& c : cases) {
    SCOPED_TRACE(c.what + ": " + c.method + " " + c.path + " " + c.body.substr(0, 200));
    Reply r;
    if (c.method == "GET") r = api.get(c.path);
    else if (c.method == "POST") r = api.post_raw(c.path, c.body);
    else if (c.method == "PATCH") {
      const Json parsed = Json::parse(c.body, nullptr, false);
      ASSERT_FALSE(parsed.is_discarded());
      r = api.patch(c.path, parsed);
    } else if (c.method == "DELETE") r = api.del(c.path);
    if (r.status == -1 && c.status == 413) {
      // The server may answer 413 and close before the client has sent the whole body.
      std::printf("[info] %s: no answer (%s); counted as refused\n", c.what.c_str(), r.error.c_str());
      EXPECT_EQ(sweep_count(), count0) << "a refused request wrote a sweep";
      continue;
    }
    ASSERT_NE(r.status, -1) << r.describe();
    EXPECT_EQ(r.status, c.status) << r.describe();
    if (c.status == 413 && r.status == 413) continue;  // the body may be empty or not JSON
    ASSERT_TRUE(r.is_json() && r.json.is_object()) << "error body is not a JSON object: " << r.describe();
    EXPECT_TRUE(r.json.contains("error") && r.json["error"].is_string()) << r.describe();
    EXPECT_TRUE(r.json.contains("field")) << "no \"field\" key: " << r.describe();
    if (!c.fields.empty()) {
      const Json got = r.json.value("field", Json("<absent>"));
      EXPECT_NE(std::find(c.fields.begin(), c.fields.end(), got), c.fields.end())
          << "field " << got.dump() << ", expected one of " << Json(c.fields).dump() << "; " << r.describe();
    }
    if (!c.message_has.empty()) {
      EXPECT_NE(r.json.value("error", "").find(c.message_has), std::string::npos) << r.describe();
    }
    if (c.status == 405) {
      EXPECT_FALSE(r.header("Allow").empty()) << "405 without an Allow header";
    }
    EXPECT_EQ(sweep_count(), count0) << "a refused request wrote a sweep";
  }

  // The refused PATCHes changed nothing either.
  const Json after_summary = sweep(api, id);
  EXPECT_EQ(after_summary["priority"], before_summary["priority"]);
  EXPECT_EQ(after_summary["counts"], before_summary["counts"]);
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 0);
}

// The contact law by name (issue 30): accepted, stored as its value, found by name or value.
TEST_F(BadRequests, TheContactLawIsGivenByNameAndStoredAsItsValue) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  Json b = valid();
  b["params"]["normal_law"] = "hertz_material";
  b["params"]["dt"] = 0.04;
  const long long id = submit(api, b)["id"];
  const Json jobs = api.get_ok("/api/sweeps/" + std::to_string(id) + "/jobs");
  ASSERT_FALSE(jobs["jobs"].empty()) << jobs.dump();
  const long long job = jobs["jobs"][0]["id"];
  const Json params = api.get_ok("/api/jobs/" + std::to_string(job))["params"];
  EXPECT_EQ(params["normal_law"], 1) << params.dump();
  EXPECT_EQ(params["youngs_modulus"], 50.0) << params.dump();
  for (const char* query : {"/api/results?normal_law=hertz_material", "/api/results?normal_law=1"})
    EXPECT_EQ(api.get(query).status, 200) << query;
}

// Every route that reads a body or a path id, through a table of malformed and extreme
// inputs (issue 6): wrong types, NaN and infinities (as JSON can't hold them: bare words, and
// as strings), negative and zero values, a huge N, empty, enormous and deeply nested bodies,
// unknown and empty keys. Each answer is 4xx with {"error", "field"} naming the field where
// one is at fault; the server keeps answering; and nothing changes — no sweep, no result, the
// claimed job still running at attempt 1 with no result, the queued one still queued.
TEST_F(BadRequests, EveryDoorRefusesMalformedAndExtremeInput) {
  // The fake claim below must outlive the whole table (about a hundred requests, some of
  // 65 MiB, each checked with four reads) on a slow or sanitizer build too: a long lease.
  Server& server = start_server({.workers = 0, .lease_s = 600});
  Api& api = server.api();
  const std::string version = api.get_ok("/api/health")["engine"].at("version");
  const long long sweep_id = submit(api, {{"name", "two"}, {"preset", "draft"}, {"params", tiny_params()},
                                          {"seeds", 2}})["id"];
  const Json claimed = api.post_ok("/api/worker/claim",
                                   {{"worker_id", "w"}, {"host", "h"}, {"engine_version", version}});
  const long long job_id = claimed["job"]["id"];
  const int attempt = claimed["job"]["attempt"];
  const std::string sw = "/api/sweeps/" + std::to_string(sweep_id);
  const std::string wj = "/api/worker/jobs/" + std::to_string(job_id);
  const Json null = nullptr;
  const std::vector<Json> whole{null, "json", "body"};  // no single field, or the whole body

  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string deep_object = [] {
    std::string b;
    for (int k = 0; k < 5000; ++k) b += R"({"a":)";
    b += "1";
    for (int k = 0; k < 5000; ++k) b += "}";
    return b;
  }();
  const std::string mib2(2 << 20, 'x');          // over the 1 MiB cap of people's routes
  const std::string mib65((65 << 20) + 7, 'x');  // over the 64 MiB cap of the result route

  const auto sweep_with = [](const char* key, const Json& v) {
    Json b = {{"name", "x"}, {"preset", "draft"}, {"params", tiny_params()}};
    b[key] = v;
    return b.dump();
  };
  const auto param = [](const char* key, const Json& v) {
    Json b = {{"name", "x"}, {"preset", "draft"}, {"params", tiny_params()}};
    b["params"][key] = v;
    return b.dump();
  };
  const auto heartbeat = [&](const Json& progress) {
    return Json{{"worker_id", "w"}, {"attempt", attempt}, {"progress", progress}}.dump();
  };
  const auto result_with = [&](const Json& result) {
    return Json{{"worker_id", "w"}, {"attempt", attempt}, {"result", result},
                {"provenance", {{"host", "h"}, {"started_at", 1}, {"finished_at", 2}, {"wall_time_s", 1},
                                {"engine", {{"version", version}, {"git_commit", "x"}, {"build_type", "x"}}}}}}
        .dump();
  };

  struct Door {
    std::string what, method, path, body;
    std::vector<int> statuses;  // any one of them
    std::vector<Json> fields;   // any one of them; empty: not checked
  };
  std::vector<Door> doors{
      // POST /api/sweeps
      {"NaN as a bare word", "POST", "/api/sweeps", R"({"name": "x", "gamma": [NaN]})", {400}, whole},
      {"Infinity as a bare word", "POST", "/api/sweeps", R"({"name": "x", "mu": [Infinity]})", {400}, whole},
      {"NaN as a string", "POST", "/api/sweeps", sweep_with("gamma", {"NaN"}), {400}, {"gamma[0]"}},
      {"Infinity as a string", "POST", "/api/sweeps", sweep_with("pressure", {"Infinity"}), {400}, {"pressure[0]"}},
      {"-inf as a string in params", "POST", "/api/sweeps", param("dt", "-inf"), {400}, {"params.dt"}},
      {"huge N", "POST", "/api/sweeps", param("n", 2000000), {400}, {"params.n"}},
      {"N 1e300", "POST", "/api/sweeps", param("n", 1e300), {400}, {"params.n"}},
      {"negative N", "POST", "/api/sweeps", param("n", -4), {400}, {"params.n"}},
      {"zero dt", "POST", "/api/sweeps", param("dt", 0), {400}, {"params.dt"}},
      {"negative frequency", "POST", "/api/sweeps", param("frequency", -1e-3), {400}, {"params.frequency"}},
      {"zero pressure", "POST", "/api/sweeps", sweep_with("pressure", {0}), {400}, {"pressure[0]"}},
      {"negative gamma", "POST", "/api/sweeps", sweep_with("gamma", {-0.1}), {400}, {"gamma[0]"}},
      {"max_overlap 0", "POST", "/api/sweeps", param("max_overlap", 0), {400}, {"params.max_overlap"}},
      {"bool for a number", "POST", "/api/sweeps", param("n", true), {400}, {"params.n"}},
      {"null for a number", "POST", "/api/sweeps", param("mu", nullptr), {400}, {"params.mu"}},
      {"array for a number", "POST", "/api/sweeps", param("n", {64}), {400}, {"params.n"}},
      {"seed list negative", "POST", "/api/sweeps", sweep_with("seeds", {-1}), {400}, {"seeds[0]"}},
      {"seeds huge count", "POST", "/api/sweeps", sweep_with("seeds", 1e12), {400}, {"seeds", null}},
      {"empty key", "POST", "/api/sweeps", sweep_with("", 1), {400}, {"body", null}},
      {"empty key in params", "POST", "/api/sweeps", param("", 1), {400}, {"params"}},
      {"deep array", "POST", "/api/sweeps", deep, {400}, whole},
      {"deep object", "POST", "/api/sweeps", deep_object, {400}, whole},
      {"2 MiB body", "POST", "/api/sweeps", mib2, {413}, {}},
      {"nul bytes", "POST", "/api/sweeps", std::string("{\"name\": \"a\0b\"}", 15), {400}, whole},
      {"invalid UTF-8", "POST", "/api/sweeps", "{\"name\": \"\xff\xfe\"}", {400}, whole},
      // PATCH /api/sweeps/{id}
      {"patch empty", "PATCH", sw, "", {400}, whole},
      {"patch not an object", "PATCH", sw, "[]", {400}, whole},
      {"patch deep", "PATCH", sw, deep, {400}, whole},
      {"patch 2 MiB", "PATCH", sw, mib2, {413}, {}},
      {"patch priority NaN string", "PATCH", sw, R"({"priority": "NaN"})", {400}, {"priority"}},
      {"patch priority 1e300", "PATCH", sw, R"({"priority": 1e300})", {400}, {"priority"}},
      {"patch empty key", "PATCH", sw, R"({"": 1})", {400}, {"body", null}},
      // cancel and retry take no body fields
      {"cancel with garbage", "POST", sw + "/cancel", "{", {400}, whole},
      {"cancel with a key", "POST", sw + "/cancel", R"({"all": true})", {400}, {"all"}},
      {"retry deep", "POST", sw + "/retry", deep, {400}, whole},
      // path ids
      {"id not a number", "GET", "/api/sweeps/abc", "", {404}, {}},
      {"id overflows", "GET", "/api/sweeps/99999999999999999999999", "", {404}, {"id"}},
      {"negative id", "GET", "/api/jobs/-1", "", {404}, {}},
      {"job id overflows", "GET", "/api/jobs/99999999999999999999999/snapshot", "", {404}, {"id"}},
      {"snapshot of a queued job", "GET", "/api/jobs/" + std::to_string(job_id) + "/snapshot", "", {404}, {"id"}},
      // queries
      {"jobs state bogus", "GET", sw + "/jobs?state=bogus", "", {400}, {"state"}},
      {"jobs limit -1", "GET", sw + "/jobs?limit=-1", "", {400}, {"limit"}},
      {"results pressure NaN", "GET", "/api/results?pressure=NaN", "", {400}, {"pressure"}},
      {"results gamma_min inf", "GET", "/api/results?gamma_min=inf", "", {400}, {"gamma_min"}},
      {"results offset huge", "GET", "/api/results?offset=1e300", "", {400}, {"offset"}},
      {"results given twice", "GET", "/api/results?mu=1&mu=0", "", {400}, {"mu"}},
      {"aggregate mu string", "GET", "/api/results/aggregate?mu=abc", "", {400}, {"mu"}},
      {"aggregate unknown", "GET", "/api/results/aggregate?colour=1", "", {400}, {"colour"}},
      {"sweeps takes no query", "GET", "/api/sweeps?x=1", "", {400}, {"x"}},
      // worker routes
      {"claim empty", "POST", "/api/worker/claim", "", {400}, whole},
      {"claim deep", "POST", "/api/worker/claim", deep, {400}, whole},
      {"claim worker_id a number", "POST", "/api/worker/claim", R"({"worker_id": 5, "host": "h", "engine_version": "x"})", {400}, {"worker_id"}},
      {"claim worker_id huge", "POST", "/api/worker/claim",
       Json{{"worker_id", std::string(100000, 'w')}, {"host", "h"}, {"engine_version", version}}.dump(), {400}, {"worker_id"}},
      {"claim unknown key", "POST", "/api/worker/claim", R"({"worker_id": "w2", "host": "h", "engine_version": "x", "cores": 4})", {400}, {"cores"}},
      {"claim empty key", "POST", "/api/worker/claim", R"({"": 1})", {400}, {"body", null}},
      {"claim 2 MiB", "POST", "/api/worker/claim", mib2, {413}, {}},
      {"heartbeat attempt NaN string", "POST", wj + "/heartbeat", R"({"worker_id": "w", "attempt": "NaN", "progress": {}})", {400}, {"attempt"}},
      {"heartbeat attempt 1e300", "POST", wj + "/heartbeat", R"({"worker_id": "w", "attempt": 1e300, "progress": {}})", {400}, {"attempt"}},
      {"heartbeat progress a number", "POST", wj + "/heartbeat", heartbeat(5), {400}, {"progress"}},
      // Every body through the one strict reader: a key the worker does not send is refused.
      {"heartbeat progress unknown key", "POST", wj + "/heartbeat", heartbeat({{"fracton", 0.5}}), {400},
       {"progress.fracton"}},
      {"heartbeat resumed_from unknown key", "POST", wj + "/heartbeat",
       heartbeat({{"resumed_from", {{"step", 5}, {"stepp", 6}}}}), {400}, {"progress.resumed_from.stepp"}},
      {"heartbeat phi_cycles a string", "POST", wj + "/heartbeat", heartbeat({{"phi_cycles", {0.8, "x"}}}), {400},
       {"progress.phi_cycles"}},
      {"result unknown key", "POST", wj + "/result", result_with({{"delta_phi", 0.0}, {"delta_phi_eror", 0.0}}),
       {400}, {"result.delta_phi_eror"}},
      {"heartbeat deep progress", "POST", wj + "/heartbeat",
       R"({"worker_id": "w", "attempt": 1, "progress": )" + deep + "}", {400}, whole},
      {"heartbeat 65 MiB", "POST", wj + "/heartbeat", mib65, {413}, {}},
      {"heartbeat unknown job", "POST", "/api/worker/jobs/999999/heartbeat", heartbeat(Json::object()), {404}, {}},
      {"result not an object", "POST", wj + "/result", result_with(5), {400}, {"result"}},
      {"result without delta_phi", "POST", wj + "/result", result_with(Json::object()), {400}, {}},
      {"result 65 MiB", "POST", wj + "/result", mib65, {413}, {}},
      {"result deep", "POST", wj + "/result", deep, {400}, whole},
      {"failure error a string", "POST", wj + "/failure",
       R"({"worker_id": "w", "attempt": 1, "error": "x", "retryable": "yes"})", {400}, {"error", "retryable"}},
      {"failure retryable a number", "POST", wj + "/failure",
       R"({"worker_id": "w", "attempt": 1, "error": {"error": "x", "kind": "x"}, "retryable": 1})", {400}, {"retryable"}},
      {"release attempt negative", "POST", wj + "/release", R"({"worker_id": "w", "attempt": -1})", {400, 409}, {}},
      {"release empty", "POST", wj + "/release", "", {400}, whole},
  };

  const auto state = [&] {
    const Json j = job(api, job_id);
    const Json s = sweep(api, sweep_id);
    return Json{{"sweeps", api.get_ok("/api/sweeps")["sweeps"].size()},
                {"results", api.get_ok("/api/results").value("total", -1)},
                {"job_state", j["state"]}, {"attempts", j["attempts"]}, {"worker", j["worker_id"]},
                {"result", j["result"]}, {"counts", s["counts"]}, {"priority", s["priority"]}};
  };
  const Json before = state();
  ASSERT_EQ(before["job_state"], "running") << before.dump();

  for (const Door& d : doors) {
    SCOPED_TRACE(d.what + ": " + d.method + " " + d.path + " " + d.body.substr(0, 120));
    Reply r;
    if (d.method == "GET") r = api.get(d.path);
    else if (d.method == "POST") r = api.post_raw(d.path, d.body);
    else r = api.patch_raw(d.path, d.body);
    const bool big = d.body.size() > (1u << 20);
    if (r.status == -1 && big) {
      // The server may answer 413 and close before the client has sent the whole body.
      std::printf("[info] %s: no answer (%s); counted as refused\n", d.what.c_str(), r.error.c_str());
    } else {
      ASSERT_NE(r.status, -1) << r.describe();
      EXPECT_NE(std::find(d.statuses.begin(), d.statuses.end(), r.status), d.statuses.end()) << r.describe();
      if (r.status != 413) {
        ASSERT_TRUE(r.is_json() && r.json.is_object()) << r.describe();
        EXPECT_TRUE(r.json.contains("error") && r.json["error"].is_string() &&
                    !r.json["error"].get<std::string>().empty()) << r.describe();
        EXPECT_TRUE(r.json.contains("field")) << r.describe();
        if (!d.fields.empty()) {
          const Json got = r.json.value("field", Json("<absent>"));
          EXPECT_NE(std::find(d.fields.begin(), d.fields.end(), got), d.fields.end())
              << "field " << got.dump() << ", expected one of " << Json(d.fields).dump() << "; " << r.describe();
        }
      }
    }
    ASSERT_EQ(state(), before) << "a refused request changed something";
  }
  EXPECT_TRUE(server.proc().running()) << "the server died";
}

TEST_F(BadRequests, TokenGuardsWritesOnly) {
  Server& server = start_server({.workers = 0, .token = "secret"});
  Api& api = server.api();  // carries the token
  Api anon(server.port());
  Api wrong(server.port(), "wrong");

  const Json body = valid();
  Reply r = anon.post("/api/sweeps", body);
  EXPECT_EQ(r.status, 401) << r.describe();
  r = wrong.post("/api/sweeps", body);
  EXPECT_EQ(r.status, 401) << r.describe();
  r = anon.post("/api/worker/claim", {{"worker_id", "x"}, {"host", "h"}, {"engine_version", "0.1.0"}});
  EXPECT_EQ(r.status, 401) << "worker routes follow the token rule: " << r.describe();
  EXPECT_EQ(anon.get_ok("/api/sweeps")["sweeps"].size(), 0u) << "GETs are open; nothing written";

  r = api.post("/api/sweeps", body);
  ASSERT_EQ(r.status, 201) << r.describe();
  const long long id = r.json["id"];
  r = anon.post("/api/sweeps/" + std::to_string(id) + "/cancel", Json::object());
  EXPECT_EQ(r.status, 401) << r.describe();
  r = anon.patch("/api/sweeps/" + std::to_string(id), {{"priority", 5}});
  EXPECT_EQ(r.status, 401) << r.describe();
  EXPECT_EQ(anon.get_ok("/api/sweeps/" + std::to_string(id)).value("priority", -1), 0);
  EXPECT_EQ(anon.get("/api/health").status, 200);
  EXPECT_EQ(anon.get("/api/results").status, 200);
}

TEST_F(BadRequests, PublicBindWithoutTokenRefusesToStart) {
  const std::string port_file = dir_ / "port-public";
  Child& c = spawn_server_raw({"--db", db_path(), "--port", "0", "--port-file", port_file, "--host",
                               "0.0.0.0", "--workers", "0", "--quiet"},
                              "server-public");
  const auto status = c.wait(10s);
  if (!status) {
    c.kill_and_reap();
    FAIL() << "the server kept running on 0.0.0.0 without a token; log:\n" << c.log();
  }
  EXPECT_FALSE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << describe_status(*status);
  EXPECT_NE(c.log().find("token"), std::string::npos) << "the message should mention the token:\n" << c.log();
  EXPECT_TRUE(read_file(port_file).empty()) << "it wrote a port file: it listened";
}

}  // namespace
}  // namespace svc
