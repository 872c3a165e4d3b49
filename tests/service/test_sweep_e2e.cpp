// A sweep through the real service, end to end: submit, local workers run the engine, results
// come back through /api/results, /api/results.csv and /api/jobs/{id} (server/API.md).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <ctime>
#include <mutex>
#include <sstream>
#include <thread>
#include <map>
#include <set>
#include <string>

#include "harness.hpp"

namespace svc {
namespace {

const char* const kResultFields[] = {"job_id",        "sweep_id",     "pressure",        "gamma",
                                     "mu",            "seed",         "delta_phi",       "delta_phi_err",
                                     "phi0",          "storage_modulus", "loss_modulus", "engine_version",
                                     "finished_at"};
// The CSV's first columns, as they were before the measured fields became a table (issue 31):
// they keep their places, the new fields come after them.
const char* const kCsvHeader =
    "job_id,sweep_id,pressure,gamma,mu,seed,delta_phi,delta_phi_err,phi0,storage_modulus,loss_modulus";

Json small_sweep(const std::string& name) {
  return {{"name", name},
          {"gamma", {{"log", {1e-3, 1e-1, 3}}}},
          {"mu", {0.1, 1.0}},
          {"preset", "draft"},
          {"params", tiny_params()}};
}

bool near_rel(double a, double b, double rel = 1e-9) {
  return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-300});
}

class SweepE2E : public ServiceTest {};

TEST_F(SweepE2E, SmallSweepRunsEndToEnd) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();

  const Json health = api.get_ok("/api/health");
  EXPECT_EQ(health.value("ok", false), true) << health.dump();
  ASSERT_TRUE(health.contains("engine") && health["engine"].is_object()) << health.dump();
  const std::string engine_version = health["engine"].value("version", "");
  EXPECT_FALSE(engine_version.empty()) << health.dump();
  EXPECT_TRUE(health["engine"].contains("git_commit")) << health.dump();
  EXPECT_TRUE(health["engine"].contains("build_type")) << health.dump();
  EXPECT_EQ(health["workers"].value("local", -1), 2) << health.dump();

  const Json answer = submit(api, small_sweep("e2e"));
  ASSERT_TRUE(answer.contains("id") && answer["id"].is_number_integer()) << answer.dump();
  EXPECT_EQ(answer.value("jobs", -1), 6) << answer.dump();
  EXPECT_EQ(answer.value("reused", -1), 0) << answer.dump();
  const long long id = answer["id"];
  EXPECT_EQ(answer.value("url", ""), "/api/sweeps/" + std::to_string(id)) << answer.dump();

  const Json done = wait_sweep_state(api, id, "done", 90s);
  EXPECT_EQ(done.value("total", -1), 6) << done.dump();
  EXPECT_EQ(done["counts"].value("done", -1), 6) << done.dump();
  for (const char* s : {"queued", "running", "failed", "cancelled"})
    EXPECT_EQ(done["counts"].value(s, -1), 0) << s << ": " << done.dump();
  EXPECT_NEAR(done.value("progress", -1.0), 1.0, 1e-12) << done.dump();
  EXPECT_EQ(done.value("name", ""), "e2e");
  EXPECT_EQ(done.value("reused", -1), 0);
  EXPECT_EQ(done["spec"], small_sweep("e2e")) << "spec is the submitted body";

  // The sweep is listed.
  const Json list = api.get_ok("/api/sweeps");
  ASSERT_EQ(list["sweeps"].size(), 1u) << list.dump();
  EXPECT_EQ(list["sweeps"][0].value("id", -1LL), id);

  // Results: one row per job, the documented fields, sane numbers.
  const Json page = api.get_ok("/api/results?sweep=" + std::to_string(id));
  EXPECT_EQ(page.value("total", -1), 6) << page.dump();
  EXPECT_EQ(page.value("limit", -1), 100) << "default limit";
  EXPECT_EQ(page.value("offset", -1), 0);
  EXPECT_TRUE(page.contains("next_offset") && page["next_offset"].is_null()) << page.dump();
  const auto& rows = page["results"];
  ASSERT_EQ(rows.size(), 6u) << page.dump();
  std::map<long long, double> delta_phi;  // job_id -> delta_phi
  std::set<std::pair<double, double>> combos;
  for (const auto& r : rows) {
    for (const char* f : kResultFields) EXPECT_TRUE(r.contains(f)) << f << " missing in " << r.dump();
    EXPECT_EQ(r.value("sweep_id", -1LL), id);
    EXPECT_TRUE(finite_number(r["delta_phi"])) << r.dump();
    ASSERT_TRUE(finite_number(r["phi0"])) << r.dump();
    EXPECT_GT(r["phi0"].get<double>(), 0.5) << r.dump();
    EXPECT_LT(r["phi0"].get<double>(), 0.95) << r.dump();
    EXPECT_EQ(r.value("engine_version", ""), engine_version);
    EXPECT_EQ(r.value("seed", -1), 1);
    EXPECT_NEAR(r.value("pressure", 0.0), 2e-3, 1e-15) << "draft's pressure (the engine default)";
    combos.insert({r["gamma"].get<double>(), r["mu"].get<double>()});
    delta_phi[r["job_id"].get<long long>()] = r["delta_phi"].get<double>();
  }
  EXPECT_EQ(combos.size(), 6u) << "every gamma x mu once";
  EXPECT_EQ(delta_phi.size(), 6u) << "distinct job ids";
  std::set<double> gammas, mus;
  for (const auto& [g, m] : combos) {
    gammas.insert(g);
    mus.insert(m);
  }
  ASSERT_EQ(gammas.size(), 3u);
  const double expected_gammas[] = {1e-3, 1e-2, 1e-1};
  int k = 0;
  for (double g : gammas) EXPECT_TRUE(near_rel(g, expected_gammas[k++])) << g;
  EXPECT_EQ(mus, (std::set<double>{0.1, 1.0}));
  // Order: pressure, mu, gamma, seed, job_id.
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto key = [](const Json& r) {
      return std::tuple(r["pressure"].get<double>(), r["mu"].get<double>(), r["gamma"].get<double>(),
                        r["seed"].get<long long>(), r["job_id"].get<long long>());
    };
    EXPECT_LT(key(rows[i - 1]), key(rows[i])) << "rows out of order at " << i;
  }

  // CSV: the documented header, the same rows and numbers.
  const Reply csv = api.get("/api/results.csv?sweep=" + std::to_string(id));
  ASSERT_EQ(csv.status, 200) << csv.describe();
  EXPECT_NE(csv.header("Content-Type").find("text/csv"), std::string::npos) << csv.header("Content-Type");
  const auto table = parse_csv(csv.body);
  ASSERT_GE(table.size(), 1u) << csv.body;
  std::string header;
  for (std::size_t c = 0; c < table[0].size(); ++c) header += (c ? "," : "") + table[0][c];
  // The rows' columns — the point, the measured fields of GET /api/result-fields in the
  // table's order, the engine version and time — then every other parameter, the preset and
  // the provenance.
  std::string row_columns = "job_id,sweep_id,pressure,gamma,mu,seed";
  const Json fields = api.get_ok("/api/result-fields")["fields"];
  ASSERT_GE(fields.size(), 7u) << fields.dump();
  for (const Json& f : fields) row_columns += "," + f["name"].get<std::string>();
  row_columns += ",engine_version,finished_at";
  EXPECT_EQ(header.substr(0, std::string(kCsvHeader).size()), kCsvHeader) << "the first columns keep their places";
  EXPECT_EQ(header.substr(0, row_columns.size() + 1), row_columns + ",") << header;
  const std::size_t engine_column = 6 + fields.size();
  EXPECT_NE(header.find(",n,"), std::string::npos) << header;
  EXPECT_EQ(header.substr(header.size() - std::string("wall_time_s").size()), "wall_time_s") << header;
  ASSERT_EQ(table.size(), 7u) << csv.body;
  for (std::size_t i = 1; i < table.size(); ++i) {
    ASSERT_EQ(table[i].size(), table[0].size()) << "row " << i << " of\n" << csv.body;
    const long long job_id = std::stoll(table[i][0]);
    ASSERT_TRUE(delta_phi.count(job_id)) << "csv job " << job_id << " not in the JSON results";
    EXPECT_EQ(std::stoll(table[i][1]), id);
    const double d = std::stod(table[i][6]);
    EXPECT_TRUE(near_rel(d, delta_phi[job_id], 1e-15))
        << "job " << job_id << ": csv " << table[i][6] << " vs json " << delta_phi[job_id];
    EXPECT_EQ(table[i][engine_column], engine_version);
  }

  // One job in full: its result and provenance.
  const long long job_id = delta_phi.begin()->first;
  const Json j = job(api, job_id);
  EXPECT_EQ(j.value("state", ""), "done") << j.dump();
  EXPECT_EQ(j.value("sweep_id", -1LL), id);
  EXPECT_EQ(j.value("attempts", -1), 1) << j.dump();
  EXPECT_EQ(j.value("reused", true), false);
  EXPECT_TRUE(j.contains("error") && j["error"].is_null()) << j.dump();
  for (const char* f : {"id", "params", "identity", "pressure", "gamma", "mu", "seed", "max_attempts",
                        "worker_id", "progress", "created_at", "started_at", "finished_at"})
    EXPECT_TRUE(j.contains(f)) << f << " missing in job " << j.dump().substr(0, 2000);
  ASSERT_TRUE(j.contains("params") && j["params"].is_object());
  const Json submitted_params = tiny_params();
  for (const auto& [key, value] : submitted_params.items())
    EXPECT_EQ(j["params"].value(key, Json()), value) << "params." << key;
  ASSERT_TRUE(j.contains("result") && j["result"].is_object()) << j.dump().substr(0, 2000);
  const Json& result = j["result"];
  for (const char* f : {"delta_phi", "delta_phi_err", "phi0", "storage_modulus", "loss_modulus", "params"})
    EXPECT_TRUE(result.contains(f)) << f << " missing in result";
  EXPECT_TRUE(near_rel(result.value("delta_phi", 0.0), delta_phi[job_id]));
  ASSERT_TRUE(j.contains("provenance") && j["provenance"].is_object()) << j.dump().substr(0, 2000);
  const Json& prov = j["provenance"];
  for (const char* f : {"engine_version", "git_commit", "build_type", "seed", "host", "worker_id",
                        "started_at", "finished_at", "wall_time_s"})
    EXPECT_TRUE(prov.contains(f)) << f << " missing in provenance " << prov.dump();
  EXPECT_EQ(prov.value("engine_version", ""), engine_version);
  EXPECT_EQ(prov.value("git_commit", ""), health["engine"].value("git_commit", "?"));
  EXPECT_EQ(prov.value("build_type", ""), health["engine"].value("build_type", "?"));
  EXPECT_EQ(prov.value("seed", -1), 1);
  EXPECT_FALSE(prov.value("host", "").empty());
  EXPECT_EQ(prov.value("worker_id", "").rfind("local-", 0), 0u) << prov.dump();
  EXPECT_TRUE(finite_number(prov["wall_time_s"]) && prov["wall_time_s"].get<double>() > 0) << prov.dump();

  // The sweep's job list.
  const auto jobs = sweep_jobs(api, id);
  EXPECT_EQ(jobs.size(), 6u);
  for (const auto& x : jobs) EXPECT_EQ(x.value("state", ""), "done") << x.dump();
  const Json listed = api.get_ok("/api/sweeps/" + std::to_string(id) + "/jobs?state=done");
  EXPECT_EQ(listed.value("total", -1), 6) << listed.dump().substr(0, 500);
}

TEST_F(SweepE2E, SameSweepTwiceIsReused) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();

  const Json first = submit(api, small_sweep("once"));
  const long long a = first["id"];
  wait_sweep_state(api, a, "done", 90s);

  const Json second = submit(api, small_sweep("twice"));
  const long long b = second["id"];
  EXPECT_NE(a, b);
  EXPECT_EQ(second.value("jobs", -1), 6) << second.dump();
  EXPECT_EQ(second.value("reused", -1), 6) << second.dump();
  const Json s = sweep(api, b);  // at once, no waiting
  EXPECT_EQ(s.value("state", ""), "done") << s.dump();
  EXPECT_EQ(s["counts"].value("done", -1), 6) << s.dump();
  EXPECT_EQ(s.value("reused", -1), 6) << s.dump();

  const auto ra = results(api, "sweep=" + std::to_string(a));
  const auto rb = results(api, "sweep=" + std::to_string(b));
  ASSERT_EQ(ra.size(), 6u);
  ASSERT_EQ(rb.size(), 6u);
  for (std::size_t i = 0; i < ra.size(); ++i) {  // same order: pressure, mu, gamma, seed
    EXPECT_EQ(ra[i]["gamma"], rb[i]["gamma"]);
    EXPECT_EQ(ra[i]["mu"], rb[i]["mu"]);
    EXPECT_TRUE(near_rel(ra[i]["delta_phi"].get<double>(), rb[i]["delta_phi"].get<double>()))
        << ra[i].dump() << " vs " << rb[i].dump();
    EXPECT_EQ(rb[i].value("sweep_id", -1LL), b);
  }
  for (const auto& x : sweep_jobs(api, b)) {
    EXPECT_EQ(x.value("reused", false), true) << x.dump();
    EXPECT_EQ(x.value("state", ""), "done") << x.dump();
  }
  // Without `sweep`: one row per stored result, so still 6.
  EXPECT_EQ(results(api, "").size(), 6u);
}

// API.md: "Times (`*_at`) are Unix seconds (floating point), durations `*_s` seconds."
TEST_F(SweepE2E, TimesEndingInAtAreUnixSeconds) {
  Server& server = start_server({.workers = 1, .lease_s = 10});
  Api& api = server.api();
  const long long id = submit(api, {{"name", "times"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  const Json s = wait_sweep_state(api, id, "done", 60s);
  EXPECT_TRUE(is_unix_time(s["created_at"])) << "sweep created_at: " << s["created_at"].dump();
  EXPECT_TRUE(is_unix_time(api.get_ok("/api/sweeps")["sweeps"][0]["created_at"])) << "GET /api/sweeps";
  const auto rows = results(api, "sweep=" + std::to_string(id));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(is_unix_time(rows[0]["finished_at"])) << "results finished_at: " << rows[0]["finished_at"].dump();
  const Json j = job(api, rows[0]["job_id"].get<long long>());
  for (const char* f : {"created_at", "started_at", "finished_at"})
    EXPECT_TRUE(is_unix_time(j[f])) << "job " << f << ": " << j[f].dump();
  ASSERT_TRUE(j["provenance"].is_object());
  for (const char* f : {"started_at", "finished_at"})
    EXPECT_TRUE(is_unix_time(j["provenance"][f])) << "provenance " << f << ": " << j["provenance"][f].dump();
  EXPECT_TRUE(finite_number(j["provenance"]["wall_time_s"])) << "wall_time_s stays a number";
  if (is_unix_time(j["created_at"]) && is_unix_time(j["started_at"]) && is_unix_time(j["finished_at"])) {
    const double now = static_cast<double>(std::time(nullptr));
    EXPECT_LE(j["created_at"].get<double>(), j["started_at"].get<double>()) << j.dump().substr(0, 600);
    EXPECT_LE(j["started_at"].get<double>(), j["finished_at"].get<double>()) << j.dump().substr(0, 600);
    EXPECT_NEAR(j["finished_at"].get<double>(), now, 600) << "Unix seconds, not another epoch or unit";
  }
  const Reply csv = api.get("/api/results.csv?sweep=" + std::to_string(id));
  const auto table = parse_csv(csv.body);
  ASSERT_EQ(table.size(), 2u) << csv.body;
  ASSERT_EQ(table[1].size(), table[0].size()) << csv.body;
  const std::size_t at = std::find(table[0].begin(), table[0].end(), "finished_at") - table[0].begin();
  ASSERT_LT(at, table[0].size()) << "no finished_at column: " << csv.body;
  EXPECT_TRUE(is_unix_time(Json::parse(table[1][at], nullptr, false))) << "csv finished_at: " << table[1][at];
}

// "event: NAME" / "data: JSON" blocks of a text/event-stream.
std::vector<std::pair<std::string, Json>> parse_events(const std::string& stream) {
  std::vector<std::pair<std::string, Json>> events;
  std::istringstream lines(stream);
  std::string line, name;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("event:", 0) == 0) name = line.substr(std::min(line.size(), line.find_first_not_of(' ', 6)));
    if (line.rfind("data:", 0) == 0) events.emplace_back(name, Json::parse(line.substr(5), nullptr, false));
  }
  return events;
}

bool has_sweep_done(const std::string& stream, long long id) {
  for (const auto& [n, d] : parse_events(stream))
    if (n == "sweep" && !d.is_discarded() && d.value("id", -1LL) == id && d.value("state", "") == "done") return true;
  return false;
}

// GET /api/events: a text/event-stream that reports a sweep and its jobs when they change.
TEST_F(SweepE2E, EventsStreamReportsChanges) {
  Server& server = start_server({.workers = 1, .lease_s = 10});
  Api& api = server.api();
  std::string stream, content_type;
  std::atomic<bool> connected{false};
  std::atomic<long long> watched{-1};
  std::mutex mu;
  std::thread reader([&] {
    httplib::Client c("127.0.0.1", server.port());
    c.set_connection_timeout(5, 0);
    c.set_read_timeout(5, 0);  // bounds a silent stream
    const auto deadline = Clock::now() + 30s;
    c.Get("/api/events", httplib::Headers{},
          [&](const httplib::Response& res) {
            std::lock_guard lock(mu);
            content_type = res.get_header_value("Content-Type");
            connected = true;
            return true;
          },
          [&](const char* data, std::size_t n) {
            std::lock_guard lock(mu);
            stream.append(data, n);
            // Stop once the sweep's "done" went by, or at the deadline.
            return !(watched >= 0 && has_sweep_done(stream, watched)) && Clock::now() < deadline;
          });
    connected = true;
  });
  // Connected is subscribed: the stream's cursor is set before its headers are sent.
  wait_until([&] { return connected.load(); }, 60s);
  const long long id = submit(api, {{"name", "events"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  watched = id;
  wait_sweep_state(api, id, "done", 60s);
  reader.join();

  std::lock_guard lock(mu);
  EXPECT_NE(content_type.find("text/event-stream"), std::string::npos) << content_type;
  bool job_event = false;
  for (const auto& [n, d] : parse_events(stream)) {
    EXPECT_FALSE(d.is_discarded()) << "event data is not JSON: " << stream.substr(0, 2000);
    if (n == "sweep" && d.value("id", -1LL) == id) {
      EXPECT_TRUE(d.contains("counts") && d.contains("progress") && d.contains("state")) << d.dump();
    }
    if (n == "job" && d.value("sweep_id", -1LL) == id) {
      job_event = true;
      EXPECT_TRUE(d.contains("id") && d.contains("state") && d.contains("progress")) << d.dump();
    }
  }
  EXPECT_TRUE(has_sweep_done(stream, id)) << "no sweep event with state done:\n" << stream.substr(0, 3000);
  EXPECT_TRUE(job_event) << "no job event:\n" << stream.substr(0, 3000);
}

TEST_F(SweepE2E, PresetsAndPriority) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const Json presets = api.get_ok("/api/presets");
  std::set<std::string> names, key_set;
  for (const auto& p : presets.at("presets")) {
    names.insert(p.value("name", ""));
    EXPECT_TRUE(p.contains("description")) << p.dump();
    ASSERT_TRUE(p.contains("params") && p["params"].is_object()) << p.dump();
    // Every ParamSpec key, so each preset lists the same keys, the swept ones among them.
    std::set<std::string> keys;
    for (const auto& item : p["params"].items()) keys.insert(item.key());
    if (key_set.empty()) key_set = keys;
    EXPECT_EQ(keys, key_set) << p.dump();
    for (const char* k : {"pressure", "gamma", "mu", "seed", "n", "dt", "max_overlap"})
      EXPECT_TRUE(keys.count(k)) << k << " missing: " << p.dump();
  }
  for (const char* n : {"draft", "standard", "paper"}) EXPECT_TRUE(names.count(n)) << n;

  Json body = small_sweep("prio");
  body["priority"] = 3;
  const long long id = submit(api, body)["id"];
  const Json s = sweep(api, id);
  EXPECT_EQ(s.value("priority", 0), 3);
  EXPECT_EQ(s.value("state", ""), "queued") << s.dump();
  EXPECT_EQ(s["counts"].value("queued", -1), 6) << s.dump();
  const Reply r = api.patch("/api/sweeps/" + std::to_string(id), {{"priority", -7}});
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("priority", 0), -7) << r.describe();
  EXPECT_EQ(sweep(api, id).value("priority", 0), -7);
}

}  // namespace
}  // namespace svc

namespace svc {
namespace {

// A sweep's description and tags (issue 16): given at submit, shown in summaries, edited with
// PATCH, found with ?tag=; bad values refused naming the field, nothing changed.
TEST_F(SweepE2E, DescriptionAndTagsAreStoredEditableAndFilterable) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  Json a = small_sweep("a");
  a["description"] = "finite-size check, N = 64";
  a["tags"] = {"finite-size", "n64"};
  const long long ida = submit(api, a)["id"];
  const long long idb = submit(api, small_sweep("b"))["id"];
  Json sa = sweep(api, ida);
  EXPECT_EQ(sa["description"], "finite-size check, N = 64");
  EXPECT_EQ(sa["tags"], Json::array({"finite-size", "n64"}));
  EXPECT_EQ(sweep(api, idb)["description"], "");
  EXPECT_EQ(sweep(api, idb)["tags"], Json::array());

  auto ids_with = [&](const std::string& tag) {
    std::vector<long long> ids;
    const Json list = api.get_ok("/api/sweeps?tag=" + tag);
    for (const Json& s : list["sweeps"]) ids.push_back(s["id"]);
    return ids;
  };
  EXPECT_EQ(ids_with("n64"), (std::vector<long long>{ida}));
  EXPECT_TRUE(ids_with("paper").empty());

  // Edited later: tags on b, a's description; what is not named stays.
  Json b = api.patch("/api/sweeps/" + std::to_string(idb), {{"tags", {"n64", "draft"}}}).json;
  EXPECT_EQ(b["tags"], Json::array({"n64", "draft"}));
  Json a2 = api.patch("/api/sweeps/" + std::to_string(ida), {{"description", "redone"}, {"priority", 3}}).json;
  EXPECT_EQ(a2["description"], "redone");
  EXPECT_EQ(a2["tags"], Json::array({"finite-size", "n64"}));
  EXPECT_EQ(a2["priority"], 3);
  EXPECT_EQ(ids_with("n64"), (std::vector<long long>{idb, ida}));

  // Refused, naming the field, nothing changed.
  for (const auto& [body, field] : std::vector<std::pair<Json, std::string>>{
           {{{"tags", {"ok", "has space"}}}, "tags[1]"},
           {{{"tags", {"dup", "dup"}}}, "tags[1]"},
           {{{"tags", "n64"}}, "tags"},
           {{{"tags", {"-lead"}}}, "tags[0]"},
           {{{"description", 5}}, "description"},
           {{{"description", std::string(10001, 'x')}}, "description"},
           {{{"description", "fine"}, {"priority", 0.5}}, "priority"},
           {Json::object(), "body"},
           {{{"colour", "red"}}, "colour"}}) {
    const Reply r = api.patch("/api/sweeps/" + std::to_string(ida), body);
    EXPECT_EQ(r.status, 400) << body.dump() << ": " << r.describe();
    EXPECT_EQ(r.json.value("field", ""), field) << body.dump() << ": " << r.describe();
  }
  EXPECT_EQ(sweep(api, ida)["description"], "redone");
  Json bad = small_sweep("c");
  bad["tags"] = Json::array({std::string(65, 't')});
  const Reply r = api.post("/api/sweeps", bad);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.json.value("field", ""), "tags[0]");
  EXPECT_EQ(api.get_ok("/api/sweeps")["sweeps"].size(), 2u);
}

}  // namespace
}  // namespace svc
