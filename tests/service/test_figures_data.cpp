// The data behind the web page's figures (server/API.md): GET /api/results/aggregate (means and
// standard errors over seeds), GET /api/jobs/{id}/snapshot (the final configuration), the
// per-cycle φ of a running job's progress, and the schema migrations on an existing database.
#include <sqlite3.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "harness.hpp"

#ifndef DILATANCY_SOURCE_DIR
#error "DILATANCY_SOURCE_DIR must name the source tree (for schema/migrations/)"
#endif

namespace svc {
namespace {

bool near_rel(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-300});
}

// Both null, or both numbers within `rel`.
::testing::AssertionResult same_number(const Json& got, const Json& want, double rel = 1e-12) {
  if (want.is_null() && got.is_null()) return ::testing::AssertionSuccess();
  if (!want.is_number() || !got.is_number())
    return ::testing::AssertionFailure() << "got " << got.dump() << ", want " << want.dump();
  if (!near_rel(got.get<double>(), want.get<double>(), rel))
    return ::testing::AssertionFailure() << "got " << got.dump() << ", want " << want.dump() << " (rel " << rel << ")";
  return ::testing::AssertionSuccess();
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ---- a few lines of the sqlite3 C API ------------------------------------------------------

class Db {
 public:
  explicit Db(const std::string& path, int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw std::runtime_error("sqlite3_open_v2 " + path + ": " + msg);
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw std::runtime_error("sqlite3_exec: " + msg + " in: " + sql.substr(0, 200));
    }
  }
  // The first column of every row, as text (NULL as "NULL").
  std::vector<std::string> column(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error("prepare: " + std::string(sqlite3_errmsg(db_)) + " in: " + sql);
    std::vector<std::string> out;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      out.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) throw std::runtime_error("step: " + std::string(sqlite3_errmsg(db_)) + " in: " + sql);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::string migration_sql(const std::string& file) {
  const std::string path = std::string(DILATANCY_SOURCE_DIR) + "/schema/migrations/" + file;
  const std::string text = read_file(path);
  if (text.empty()) throw std::runtime_error("cannot read " + path);
  return text;
}

// A database as a server of schema version 1 left it: 001_initial.sql and its bookkeeping
// (the table exactly as server/store.cpp creates it). `journal_mode`: "wal" as the server sets
// it, or "" to keep SQLite's default (a rollback journal).
void create_v1_database(const std::string& path, const std::vector<int>& versions,
                        const std::string& journal_mode) {
  Db db(path);
  if (!journal_mode.empty()) db.exec("PRAGMA journal_mode = " + journal_mode);
  db.exec("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY,"
          " name TEXT NOT NULL, applied_at REAL NOT NULL)");
  db.exec("BEGIN");
  db.exec(migration_sql("001_initial.sql"));
  for (int v : versions)
    db.exec("INSERT INTO schema_migrations (version, name, applied_at) VALUES (" + std::to_string(v) + ", '" +
            (v == 1 ? std::string("001_initial.sql") : std::to_string(v) + "_future.sql") + "', 1700000000.5)");
  db.exec("COMMIT");
}

// ---- sweeps ---------------------------------------------------------------------------------

using GroupKey = std::tuple<double, double, double>;  // pressure, mu, gamma

struct Expected {
  std::vector<double> delta_phi, delta_phi_err, phi0, storage, loss;
};

Json mean_of(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Per (pressure, mu, gamma), from the rows of /api/results (already in the documented order).
std::map<GroupKey, Expected> group_rows(const std::vector<Json>& rows) {
  std::map<GroupKey, Expected> out;
  for (const auto& r : rows) {
    Expected& e = out[{r["pressure"].get<double>(), r["mu"].get<double>(), r["gamma"].get<double>()}];
    const auto add = [&](std::vector<double>& to, const char* key) {
      if (r[key].is_number()) to.push_back(r[key].get<double>());
    };
    add(e.delta_phi, "delta_phi");
    add(e.delta_phi_err, "delta_phi_err");
    add(e.phi0, "phi0");
    add(e.storage, "storage_modulus");
    add(e.loss, "loss_modulus");
  }
  return out;
}

Json sem_of(const std::vector<double>& v) {
  const std::size_t n = v.size();
  if (n < 2) return nullptr;
  const double m = mean_of(v).get<double>();
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

const char* const kGroupFields[] = {"pressure", "mu",   "gamma", "n",    "delta_phi", "delta_phi_err",
                                    "delta_phi_sem", "phi0", "storage_modulus", "loss_modulus"};

// ---- the tests --------------------------------------------------------------------------------

class FiguresData : public ServiceTest {};

// GET /api/results/aggregate against the rows of GET /api/results, its filters and its errors.
TEST_F(FiguresData, AggregateEqualsTheRows) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();
  const Json body = {{"name", "aggregate"},
                     {"gamma", {1e-2, 5e-2}},
                     {"mu", {0.1, 1.0}},
                     {"seeds", 3},
                     {"preset", "draft"},
                     {"params", tiny_params()}};
  const long long id = submit(api, body)["id"];
  wait_sweep_state(api, id, "done", 90s);
  const std::string sweep_q = "sweep=" + std::to_string(id);

  const auto rows = results(api, sweep_q);
  ASSERT_EQ(rows.size(), 12u);
  const auto expected = group_rows(rows);
  ASSERT_EQ(expected.size(), 4u) << "2 gamma x 2 mu";

  const Json agg = api.get_ok("/api/results/aggregate?" + sweep_q);
  ASSERT_TRUE(agg.contains("groups") && agg["groups"].is_array()) << agg.dump();
  EXPECT_EQ(agg.value("total", -1), 4) << agg.dump();
  ASSERT_EQ(agg["groups"].size(), 4u) << agg.dump();
  auto it = expected.begin();  // std::map's order is pressure, mu, gamma: the documented one
  for (const Json& g : agg["groups"]) {
    for (const char* f : kGroupFields) EXPECT_TRUE(g.contains(f)) << f << " missing in " << g.dump();
    const auto& [p, mu, gamma] = it->first;
    const Expected& e = it->second;
    SCOPED_TRACE("group pressure " + num(p) + " mu " + num(mu) + " gamma " + num(gamma) + ": " + g.dump());
    EXPECT_TRUE(same_number(g["pressure"], p, 1e-15));
    EXPECT_TRUE(same_number(g["mu"], mu, 1e-15));
    EXPECT_TRUE(same_number(g["gamma"], gamma, 1e-15));
    EXPECT_EQ(g.value("n", -1), 3);
    ASSERT_EQ(e.delta_phi.size(), 3u);
    EXPECT_TRUE(same_number(g["delta_phi"], mean_of(e.delta_phi)));
    const Json sem = sem_of(e.delta_phi);
    ASSERT_TRUE(sem.is_number());
    EXPECT_GT(sem.get<double>(), 0) << "three seeds give three different delta_phi";
    EXPECT_TRUE(same_number(g["delta_phi_sem"], sem));
    EXPECT_TRUE(same_number(g["delta_phi_err"], sem)) << "n > 1: delta_phi_err is the standard error between seeds";
    EXPECT_EQ(g["delta_phi_err"], g["delta_phi_sem"]);
    EXPECT_TRUE(same_number(g["phi0"], mean_of(e.phi0)));
    EXPECT_TRUE(same_number(g["storage_modulus"], mean_of(e.storage)));
    EXPECT_TRUE(same_number(g["loss_modulus"], mean_of(e.loss)));
    ++it;
  }

  // Filters: the same groups, fewer of them.
  const Json by_mu = api.get_ok("/api/results/aggregate?" + sweep_q + "&mu=0.1");
  EXPECT_EQ(by_mu.value("total", -1), 2) << by_mu.dump();
  ASSERT_EQ(by_mu["groups"].size(), 2u) << by_mu.dump();
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(by_mu["groups"][k], agg["groups"][k]) << "mu = 0.1 sorts first";
  const Json by_gamma = api.get_ok("/api/results/aggregate?" + sweep_q + "&gamma=0.05&mu=1");
  ASSERT_EQ(by_gamma["groups"].size(), 1u) << by_gamma.dump();
  EXPECT_EQ(by_gamma["groups"][0], agg["groups"][3]);
  const Json by_range = api.get_ok("/api/results/aggregate?" + sweep_q + "&gamma_min=0.02&gamma_max=0.1");
  EXPECT_EQ(by_range.value("total", -1), 2) << by_range.dump();
  const Json by_p = api.get_ok("/api/results/aggregate?" + sweep_q + "&pressure=0.002");
  EXPECT_EQ(by_p["groups"], agg["groups"]) << "draft's pressure is 2e-3";
  const Json other_p = api.get_ok("/api/results/aggregate?" + sweep_q + "&pressure=0.001");
  EXPECT_EQ(other_p.value("total", -1), 0) << other_p.dump();
  EXPECT_TRUE(other_p["groups"].is_array() && other_p["groups"].empty()) << other_p.dump();
  // Without `sweep`: every stored result, here the same 12.
  EXPECT_EQ(api.get_ok("/api/results/aggregate")["groups"], agg["groups"]);

  // Refused queries: 400 naming the parameter; an unknown sweep is 404.
  for (const auto& [query, field] : std::vector<std::pair<std::string, std::string>>{
           {"bogus=1", "bogus"},
           {sweep_q + "&limit=10", "limit"},
           {sweep_q + "&offset=0", "offset"},
           {sweep_q + "&seed=1", "seed"},
           {"mu=abc", "mu"},
           {"pressure=", "pressure"},
           {"sweep=0", "sweep"}}) {
    const Reply r = api.get("/api/results/aggregate?" + query);
    EXPECT_EQ(r.status, 400) << query << ": " << r.describe();
    EXPECT_EQ(r.is_json() ? r.json.value("field", Json()) : Json(), field) << query << ": " << r.describe();
  }
  const Reply missing = api.get("/api/results/aggregate?sweep=999999");
  EXPECT_EQ(missing.status, 404) << missing.describe();
  EXPECT_EQ(missing.is_json() ? missing.json.value("field", Json()) : Json(), "sweep") << missing.describe();

  // Seeds 1 (another sweep, its jobs reused from the first): n = 1, no standard error between
  // seeds, and delta_phi_err is the run's own.
  Json single = body;
  single["name"] = "aggregate-1";
  single["seeds"] = 1;
  const long long id1 = submit(api, single)["id"];
  wait_sweep_state(api, id1, "done", 60s);
  const auto rows1 = results(api, "sweep=" + std::to_string(id1));
  ASSERT_EQ(rows1.size(), 4u);
  const Json agg1 = api.get_ok("/api/results/aggregate?sweep=" + std::to_string(id1));
  ASSERT_EQ(agg1["groups"].size(), 4u) << agg1.dump();
  for (std::size_t k = 0; k < 4; ++k) {
    const Json& g = agg1["groups"][k];
    const Json& r = rows1[k];  // one row per group, in the same order
    SCOPED_TRACE(g.dump() + " vs row " + r.dump());
    EXPECT_EQ(g.value("n", -1), 1);
    EXPECT_TRUE(g.contains("delta_phi_sem") && g["delta_phi_sem"].is_null());
    ASSERT_TRUE(finite_number(r["delta_phi_err"])) << "measured_cycles 2 gives the run an error";
    EXPECT_TRUE(same_number(g["delta_phi_err"], r["delta_phi_err"]));
    EXPECT_TRUE(same_number(g["delta_phi"], r["delta_phi"]));
    EXPECT_TRUE(same_number(g["phi0"], r["phi0"]));
    EXPECT_TRUE(same_number(g["mu"], r["mu"], 1e-15));
    EXPECT_TRUE(same_number(g["gamma"], r["gamma"], 1e-15));
  }
}

// Without `sweep`, results at one (pressure, mu, gamma) but of different N or frequency are
// separate groups, not seeds of one (issue 15): a group varies in its seed only, carries its
// parameters (less the seed), its engine version and its seeds, and `grouped_by` names what
// it shares.
TEST_F(FiguresData, AggregateSplitsDifferentParametersAtOnePoint) {
  Server& server = start_server({.workers = 2, .lease_s = 10});
  Api& api = server.api();
  const Json base = {{"name", "n64"}, {"gamma", {1e-2}}, {"mu", {0.5}}, {"seeds", 2},
                     {"preset", "draft"}, {"params", tiny_params()}};
  Json n68 = base, f02 = base;
  n68["name"] = "n68";
  n68["params"]["n"] = 68;
  f02["name"] = "f02";
  f02["params"]["frequency"] = 0.02;
  // In the documented order: pressure, mu, gamma, then n, then frequency.
  struct Part {
    Json body;
    long long n;
    double frequency;
    long long id = 0;
  };
  std::vector<Part> parts{{base, 64, 0.01}, {f02, 64, 0.02}, {n68, 68, 0.01}};
  for (Part& p : parts) p.id = submit(api, p.body)["id"];
  for (const Part& p : parts) wait_sweep_state(api, p.id, "done", 60s);

  const Json agg = api.get_ok("/api/results/aggregate");
  ASSERT_TRUE(agg.contains("grouped_by") && agg["grouped_by"].is_array()) << agg.dump();
  std::set<std::string> grouped_by;
  for (const Json& k : agg["grouped_by"]) grouped_by.insert(k.get<std::string>());
  for (const char* k : {"pressure", "mu", "gamma", "n", "frequency", "dt", "transient_cycles", "measured_cycles",
                        "phi_ini", "engine_version"})
    EXPECT_TRUE(grouped_by.count(k)) << k << " missing in grouped_by " << agg["grouped_by"].dump();
  EXPECT_FALSE(grouped_by.count("seed")) << "the seed is what a group averages over";
  EXPECT_EQ(agg.value("total", -1), 3) << "one point, three parameter sets, two seeds each: " << agg.dump();
  ASSERT_EQ(agg["groups"].size(), 3u) << agg.dump();

  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Part& p = parts[k];
    const Json& g = agg["groups"][k];
    SCOPED_TRACE("sweep " + p.body["name"].get<std::string>() + ": " + g.dump());
    for (const char* f : kGroupFields) EXPECT_TRUE(g.contains(f)) << f;
    EXPECT_TRUE(same_number(g["pressure"], 2e-3, 1e-15));
    EXPECT_TRUE(same_number(g["mu"], 0.5, 1e-15));
    EXPECT_TRUE(same_number(g["gamma"], 1e-2, 1e-15));
    ASSERT_TRUE(g.contains("params") && g["params"].is_object());
    EXPECT_EQ(g["params"].value("n", -1LL), p.n);
    EXPECT_TRUE(same_number(g["params"]["frequency"], p.frequency, 1e-15));
    EXPECT_FALSE(g["params"].contains("seed"));
    for (const auto& item : g["params"].items()) EXPECT_TRUE(grouped_by.count(item.key())) << item.key();
    EXPECT_EQ(g["seeds"], Json::array({1, 2}));
    EXPECT_EQ(g.value("n", -1), 2);

    // The sweep's own rows, and its own aggregate: the same group.
    const std::string q = "sweep=" + std::to_string(p.id);
    const auto rows = results(api, q);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(g.value("engine_version", ""), rows[0].value("engine_version", "?"));
    const Expected e = group_rows(rows).begin()->second;
    EXPECT_TRUE(same_number(g["delta_phi"], mean_of(e.delta_phi)));
    EXPECT_TRUE(same_number(g["delta_phi_sem"], sem_of(e.delta_phi)));
    EXPECT_TRUE(same_number(g["phi0"], mean_of(e.phi0)));
    const Json own = api.get_ok("/api/results/aggregate?" + q);
    ASSERT_EQ(own["groups"].size(), 1u) << own.dump();
    EXPECT_EQ(own["groups"][0], g);
    EXPECT_EQ(own["grouped_by"], agg["grouped_by"]);
    const Json jobs = Json(sweep_jobs(api, p.id));
    ASSERT_EQ(jobs.size(), 2u);
    Json params = jobs[0]["params"];
    params.erase("seed");
    EXPECT_EQ(g["params"], params) << "the job's canonical parameters less the seed";
  }
  // The point filter keeps all three apart.
  const Json at_point = api.get_ok("/api/results/aggregate?pressure=0.002&mu=0.5&gamma=0.01");
  EXPECT_EQ(at_point["groups"], agg["groups"]);

  // Every parameter is a filter (issue 16), on the rows, the CSV and the aggregate.
  auto sweeps_of = [](const std::vector<Json>& rows) {
    std::set<long long> s;
    for (const Json& r : rows) s.insert(r["sweep_id"].get<long long>());
    return s;
  };
  EXPECT_EQ(sweeps_of(results(api, "n=68")), (std::set<long long>{parts[2].id}));
  EXPECT_EQ(sweeps_of(results(api, "n=64")), (std::set<long long>{parts[0].id, parts[1].id}));
  EXPECT_EQ(sweeps_of(results(api, "frequency=0.02")), (std::set<long long>{parts[1].id}));
  EXPECT_EQ(sweeps_of(results(api, "n=64&frequency=0.01&seed=2")), (std::set<long long>{parts[0].id}));
  EXPECT_EQ(results(api, "n=64&frequency=0.01&seed=2").size(), 1u);
  EXPECT_EQ(results(api, "preset=draft").size(), 6u);
  EXPECT_TRUE(results(api, "preset=paper").empty());
  const std::string version = results(api, "")[0]["engine_version"];
  EXPECT_EQ(results(api, "engine_version=" + version).size(), 6u);
  EXPECT_TRUE(results(api, "engine_version=0.0.0-other").empty());
  EXPECT_TRUE(results(api, "host=no-such-host").empty());
  EXPECT_EQ(api.get_ok("/api/results/aggregate?frequency=0.02")["groups"].size(), 1u);
  const Reply bad = api.get("/api/results?n=many");
  EXPECT_EQ(bad.status, 400) << bad.describe();
  EXPECT_EQ(bad.json.value("field", ""), "n");
  // The CSV: every parameter and the provenance as columns.
  const auto table = parse_csv(api.get("/api/results.csv?n=68").body);
  ASSERT_EQ(table.size(), 3u);
  std::map<std::string, std::size_t> col;
  for (std::size_t c = 0; c < table[0].size(); ++c) col[table[0][c]] = c;
  for (const char* c : {"n", "frequency", "dt", "phi_ini", "transient_cycles", "preset", "git_commit", "build_type",
                        "host", "worker_id", "started_at", "wall_time_s"})
    EXPECT_TRUE(col.count(c)) << c << " is not a CSV column";
  for (std::size_t r = 1; r < table.size(); ++r) {
    ASSERT_EQ(table[r].size(), table[0].size());
    EXPECT_EQ(table[r][col["n"]], "68");
    EXPECT_EQ(table[r][col["preset"]], "draft");
    EXPECT_EQ(std::stod(table[r][col["frequency"]]), 0.01);
  }
}

// GET /api/jobs/{id}/snapshot: 404 before the job is done, the engine's dump_json after.
TEST_F(FiguresData, SnapshotOfADoneJob) {
  Server& server = start_server({.workers = 0, .lease_s = 10});
  Api& api = server.api();
  const long long id = submit(api, {{"name", "snap"}, {"preset", "draft"}, {"params", tiny_params()}})["id"];
  const auto jobs = sweep_jobs(api, id);
  ASSERT_EQ(jobs.size(), 1u);
  const long long job_id = jobs[0]["id"];
  const std::string path = "/api/jobs/" + std::to_string(job_id) + "/snapshot";

  for (const std::string& p : {path, std::string("/api/jobs/999999/snapshot")}) {
    const Reply r = api.get(p);
    EXPECT_EQ(r.status, 404) << p << ": " << r.describe();
    EXPECT_EQ(r.is_json() ? r.json.value("field", Json()) : Json(), "id") << p << ": " << r.describe();
  }
  EXPECT_EQ(job(api, job_id).value("state", ""), "queued");

  start_worker(server, "snap");
  wait_sweep_state(api, id, "done", 60s);
  const Reply r = api.get(path);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_NE(r.header("Content-Type").find("application/json"), std::string::npos) << r.header("Content-Type");
  ASSERT_TRUE(r.is_json() && r.json.is_object()) << r.describe();
  const Json& s = r.json;

  ASSERT_TRUE(s.contains("box") && s["box"].is_object()) << r.body.substr(0, 500);
  ASSERT_TRUE(finite_number(s["box"]["lx"])) << s["box"].dump();
  EXPECT_GT(s["box"]["lx"].get<double>(), 0);
  EXPECT_TRUE(finite_number(s["box"]["ly"]) && s["box"]["ly"].get<double>() > 0) << s["box"].dump();
  EXPECT_EQ(s["box"].value("periodic_y", true), false) << "walls bound the box in y";

  ASSERT_TRUE(s.contains("particles") && s["particles"].is_object()) << r.body.substr(0, 500);
  const Json& p = s["particles"];
  for (const char* k : {"x", "y", "diameter"}) {
    ASSERT_TRUE(p.contains(k) && p[k].is_array()) << k;
    EXPECT_EQ(p[k].size(), 64u) << "particles." << k << ": one per bulk disk (n = 64)";
    for (const Json& v : p[k]) ASSERT_TRUE(finite_number(v)) << "particles." << k << ": " << v.dump();
  }
  // The engine's size mix: N/4 disks each of 1, 0.9, 0.8, 0.7 d0, so the mean is 0.85.
  std::map<double, int> sizes;
  double sum = 0;
  for (const Json& d : p["diameter"]) {
    sizes[d.get<double>()]++;
    sum += d.get<double>();
  }
  EXPECT_NEAR(sum / static_cast<double>(p["diameter"].size()), 0.85, 1e-12);
  EXPECT_EQ(sizes, (std::map<double, int>{{0.7, 16}, {0.8, 16}, {0.9, 16}, {1.0, 16}}));
  const double lx = s["box"]["lx"].get<double>();
  for (const Json& x : p["x"]) {
    EXPECT_GE(x.get<double>(), 0) << "x is wrapped into [0, lx)";
    EXPECT_LE(x.get<double>(), lx);
  }

  ASSERT_TRUE(s.contains("walls") && s["walls"].is_object()) << r.body.substr(0, 500);
  const Json& w = s["walls"];
  for (const char* k : {"diameter", "y_bottom", "y_top"}) EXPECT_TRUE(finite_number(w[k])) << "walls." << k << ": " << w.dump().substr(0, 300);
  if (finite_number(w["y_bottom"]) && finite_number(w["y_top"])) {
    EXPECT_LT(w["y_bottom"].get<double>(), w["y_top"].get<double>());
  }
  std::size_t wall_disks = 0;
  for (const char* row : {"bottom", "top"}) {
    ASSERT_TRUE(w.contains(row) && w[row].is_object()) << "walls." << row;
    ASSERT_TRUE(w[row]["x"].is_array() && w[row]["y"].is_array()) << "walls." << row;
    EXPECT_FALSE(w[row]["x"].empty()) << "walls." << row;
    EXPECT_EQ(w[row]["x"].size(), w[row]["y"].size()) << "walls." << row;
    if (wall_disks == 0) wall_disks = w[row]["x"].size();
    EXPECT_EQ(w[row]["x"].size(), wall_disks) << "both rows have N_w disks";
  }
  if (finite_number(w["diameter"])) {
    EXPECT_NEAR(wall_disks * w["diameter"].get<double>(), lx, 1e-9 * lx) << "L0 = N_w d0";
  }

  ASSERT_TRUE(s.contains("contacts") && s["contacts"].is_array()) << r.body.substr(0, 500);
  const Json& contacts = s["contacts"];
  ASSERT_FALSE(contacts.empty()) << "a packing under pressure has contacts";
  int positive = 0, with_wall = 0;
  for (const Json& c : contacts) {
    for (const char* k : {"i", "j", "normal", "tangential", "sliding", "wall"})
      ASSERT_TRUE(c.contains(k)) << k << " missing in " << c.dump();
    ASSERT_TRUE(finite_number(c["normal"])) << c.dump();
    EXPECT_TRUE(finite_number(c["tangential"])) << c.dump();
    if (c["normal"].get<double>() > 0) ++positive;
    EXPECT_LT(c["i"].get<long long>(), 64) << c.dump();
    if (c["wall"] == true) {
      ++with_wall;
      EXPECT_TRUE(c.value("row", "") == "bottom" || c.value("row", "") == "top") << c.dump();
    } else {
      EXPECT_LT(c["j"].get<long long>(), 64) << c.dump();
    }
  }
  EXPECT_GT(positive, 0) << "at least one contact pushes";
  EXPECT_GT(with_wall, 0) << "the walls carry the pressure";
}

// A running job's progress carries φ at the end of each shear cycle so far, growing live, and
// it is a prefix of the result's transient_phi_cycles + phi_cycles.
TEST_F(FiguresData, PhiPerCycleGrowsLive) {
  Server& server = start_server({.workers = 0, .lease_s = 1.5});  // heartbeats every 0.5 s
  Api& api = server.api();
  // 6 cycles (2 transient, 4 measured). The run holds at 60 % of its progress, a few cycles in,
  // until `release` exists: its heartbeats show the list part-way however fast the engine is,
  // and it grows to all 6 after the release.
  const Json params = {{"n", 400}, {"frequency", 3e-4}, {"transient_cycles", 2}, {"measured_cycles", 4},
                       {"samples_per_cycle", 10}, {"growth_steps", 1000}};
  const long long id = submit(api, {{"name", "live"}, {"preset", "draft"}, {"params", params}})["id"];
  const long long job_id = sweep_jobs(api, id)[0]["id"];
  const std::string release = dir_ / "release";
  Child& worker = start_worker(server, "live", {}, hold_env(0.6, release));

  std::vector<Json> seen;  // each distinct progress.phi_cycles seen while running, in order
  Json last;
  const auto record = [&] {
    last = job(api, job_id);
    if (last.value("state", "") == "running" && last["progress"].is_object() && last["progress"].contains("phi_cycles")) {
      const Json& pc = last["progress"]["phi_cycles"];
      if (pc.is_array() && !pc.empty() && (seen.empty() || seen.back() != pc)) seen.push_back(pc);
    }
    return last.value("state", "");
  };
  // Held, and a heartbeat from the hold seen (it reports the hold's fraction).
  ASSERT_TRUE(wait_until([&] {
    const std::string state = record();
    const Json& p = last["progress"];
    return state == "running" && holds_in(worker.log()) == 1 && p.is_object() &&
           finite_number(p.value("fraction", Json())) && p["fraction"].get<double>() >= 0.6;
  }, 120s, 50ms)) << "the run was not seen held: " << last.dump().substr(0, 1000) << "\nworker log:\n"
                  << tail(worker.log(), 20);
  const Json held = last["progress"].value("phi_cycles", Json());
  ASSERT_TRUE(held.is_array() && !held.empty()) << "no φ per cycle while held: " << last.dump().substr(0, 1000);
  EXPECT_LT(held.size(), 6u) << "held part-way, not at the end: " << held.dump();

  create_file(release);
  const bool finished = wait_until([&] {
    const std::string state = record();
    return state != "queued" && state != "running";
  }, 120s, 50ms);
  ASSERT_TRUE(finished) << "job not done in 120 s: " << last.dump().substr(0, 1000);
  ASSERT_EQ(last.value("state", ""), "done") << last.dump().substr(0, 1000);

  std::string lengths;
  for (const Json& list : seen) {  // piecewise: " " + to_string(…) trips a false -Wrestrict in GCC 12
    lengths += ' ';
    lengths += std::to_string(list.size());
  }
  std::printf("[ info     ] progress.phi_cycles lengths seen while running:%s (held at %zu)\n", lengths.c_str(),
              held.size());
  for (std::size_t k = 1; k < seen.size(); ++k)
    EXPECT_GT(seen[k].size(), seen[k - 1].size()) << "the list grows: " << seen[k - 1].dump() << " then " << seen[k].dump();

  const Json& result = last["result"];
  ASSERT_TRUE(result.is_object()) << last.dump().substr(0, 1000);
  ASSERT_TRUE(result.contains("transient_phi_cycles") && result["transient_phi_cycles"].is_array());
  ASSERT_TRUE(result.contains("phi_cycles") && result["phi_cycles"].is_array());
  EXPECT_EQ(result["transient_phi_cycles"].size(), 2u) << result["transient_phi_cycles"].dump();
  EXPECT_EQ(result["phi_cycles"].size(), 4u) << result["phi_cycles"].dump();
  std::vector<double> all;
  for (const char* k : {"transient_phi_cycles", "phi_cycles"})
    for (const Json& v : result[k]) {
      ASSERT_TRUE(finite_number(v)) << k << ": " << result[k].dump();
      all.push_back(v.get<double>());
    }
  EXPECT_LT(held.size(), all.size()) << "the list grew after the hold: " << held.dump();
  for (const Json& list : seen) {
    ASSERT_LE(list.size(), all.size()) << list.dump();
    for (std::size_t i = 0; i < list.size(); ++i) {
      ASSERT_TRUE(finite_number(list[i])) << list.dump();
      const double v = list[i].get<double>();
      EXPECT_GT(v, 0.5) << list.dump();
      EXPECT_LT(v, 0.95) << list.dump();
      EXPECT_TRUE(near_rel(v, all[i], 1e-12))
          << "progress.phi_cycles[" << i << "] = " << num(v) << ", the result's cycle " << i << " = " << num(all[i]);
    }
  }
  // The mean of the measured cycles less φ0 is δφ (eq. (11)).
  double mean = 0;
  for (const Json& v : result["phi_cycles"]) mean += v.get<double>();
  mean /= static_cast<double>(result["phi_cycles"].size());
  EXPECT_TRUE(near_rel(result.value("delta_phi", 0.0), mean - result.value("phi0", 0.0), 1e-9)) << result.value("delta_phi", 0.0);
}

// A database of schema version 1 with a result in it: the server applies 002 and serves the
// old result unchanged; it has no snapshot.
// Branches number their migrations apart (003 on one, 004 on another): a database that has a
// later migration but lacks an earlier one gets the earlier one too, not only those above its
// highest version. Here: 001 and 004 applied, 002 missing.
TEST_F(FiguresData, AppliesAMissingEarlierMigration) {
  const std::string db = dir_ / "gap.sqlite";
  create_v1_database(db, {1}, "wal");
  {
    Db d(db);
    d.exec("BEGIN");
    d.exec(migration_sql("004_study.sql"));
    d.exec("INSERT INTO schema_migrations (version, name, applied_at) VALUES (4, '004_study.sql', 1700000000.5)");
    d.exec("COMMIT");
  }
  start_server({.workers = 0}, db);
  Db d(db, SQLITE_OPEN_READONLY);
  // 002 and 003 were missing below the recorded 004: both applied, in order (and every later
  // one, 005 on: however many there are).
  std::vector<std::string> expected{"1", "2", "3", "4"};
  for (const auto& f : std::filesystem::directory_iterator(std::string(DILATANCY_SOURCE_DIR) + "/schema/migrations")) {
    const std::string name = f.path().filename().string();
    if (name.size() > 4 && name.substr(name.size() - 4) == ".sql" && std::stoi(name.substr(0, 3)) > 4)
      expected.push_back(std::to_string(std::stoi(name.substr(0, 3))));
  }
  std::sort(expected.begin() + 4, expected.end(), [](const std::string& a, const std::string& b) { return std::stoi(a) < std::stoi(b); });
  EXPECT_EQ(d.column("SELECT version FROM schema_migrations ORDER BY version"), expected);
  const auto columns = d.column("SELECT name FROM pragma_table_info('results')");
  EXPECT_NE(std::find(columns.begin(), columns.end(), "snapshot"), columns.end()) << "002 was applied after 004";
  EXPECT_NE(std::find(columns.begin(), columns.end(), "slurm_job"), columns.end()) << "003 was applied after 004";
}

TEST_F(FiguresData, MigratesAVersion1Database) {
  const std::string db = dir_ / "v1.sqlite";
  create_v1_database(db, {1}, "");
  const double delta_phi = 1.2345678901234567e-3, delta_phi_err = 2.5e-4, phi0 = 0.81234567890123456,
               storage = 3.21e-2;
  const Json old_result = {{"delta_phi", delta_phi}, {"delta_phi_err", delta_phi_err}, {"phi0", phi0},
                           {"storage_modulus", storage}, {"loss_modulus", nullptr}, {"note", "from schema 1"}};
  const Json old_params = {{"n", 64}, {"pressure", 2e-3}, {"gamma", 0.01}, {"mu", 0.5}, {"seed", 7}};
  {
    Db d(db);
    d.exec("BEGIN");
    d.exec("INSERT INTO sweeps (id, name, priority, spec, created_at) VALUES"
           " (1, 'old', 0, '{\"name\": \"old\"}', 1700000000.25)");
    d.exec("INSERT INTO results (id, identity, job_id, pressure, gamma, mu, seed, delta_phi, delta_phi_err,"
           " phi0, storage_modulus, loss_modulus, result, engine_version, git_commit, build_type, host,"
           " worker_id, started_at, finished_at, wall_time_s) VALUES (1, 'old-identity', 1, 2e-3, 0.01, 0.5, 7, " +
           num(delta_phi) + ", " + num(delta_phi_err) + ", " + num(phi0) + ", " + num(storage) + ", NULL, '" +
           old_result.dump() + "', '0.0.1-old', 'abc123', 'Release', 'oldhost', 'old-worker',"
           " 1700000001.0, 1700000002.5, 1.5)");
    d.exec("INSERT INTO jobs (id, sweep_id, priority, identity, params, pressure, gamma, mu, seed, state,"
           " attempts, max_attempts, worker_id, result_id, reused, created_at, started_at, finished_at)"
           " VALUES (1, 1, 0, 'old-identity', '" + old_params.dump() + "', 2e-3, 0.01, 0.5, 7, 'done',"
           " 1, 3, 'old-worker', 1, 0, 1700000000.25, 1700000001.0, 1700000002.5)");
    d.exec("COMMIT");
  }

  Server& server = start_server({.workers = 0}, db);
  Api& api = server.api();
  {
    Db d(db, SQLITE_OPEN_READONLY);
    // Every migration in schema/migrations/ ran, in order (1, 2, ... however many there are).
    std::vector<std::string> expected;
    for (const auto& f : std::filesystem::directory_iterator(std::string(DILATANCY_SOURCE_DIR) + "/schema/migrations"))
      if (f.path().extension() == ".sql") expected.push_back(std::to_string(std::stoi(f.path().filename().string())));
    std::sort(expected.begin(), expected.end(), [](const std::string& a, const std::string& b) { return std::stoi(a) < std::stoi(b); });
    ASSERT_GE(expected.size(), 4u);
    EXPECT_EQ(d.column("SELECT version FROM schema_migrations ORDER BY version"), expected);
    const auto job_columns = d.column("SELECT name FROM pragma_table_info('jobs')");
    for (const char* c : {"estimated_s", "host", "slurm_job"})
      EXPECT_NE(std::find(job_columns.begin(), job_columns.end(), c), job_columns.end()) << "003 adds jobs." << c;
    const auto result_columns = d.column("SELECT name FROM pragma_table_info('results')");
    for (const char* c : {"cpu_time_s", "slurm_job"})
      EXPECT_NE(std::find(result_columns.begin(), result_columns.end(), c), result_columns.end()) << "results." << c;
    EXPECT_EQ(d.column("SELECT name FROM sqlite_master WHERE type = 'table' AND name = 'study_points'"),
              (std::vector<std::string>{"study_points"})) << "004 adds study_points";
    EXPECT_EQ(d.column("SELECT name FROM schema_migrations WHERE version = 2"),
              (std::vector<std::string>{"002_snapshots.sql"}));
    const auto columns = d.column("SELECT name FROM pragma_table_info('results')");
    EXPECT_NE(std::find(columns.begin(), columns.end(), "snapshot"), columns.end()) << "002 adds results.snapshot";
    EXPECT_NE(std::find(columns.begin(), columns.end(), "cpu_time_s"), columns.end()) << "004 adds results.cpu_time_s";
    EXPECT_EQ(d.column("SELECT name FROM sqlite_master WHERE name = 'study_points'"),
              (std::vector<std::string>{"study_points"}));
  }

  for (const std::string& q : {std::string("sweep=1"), std::string("")}) {
    const auto rows = results(api, q);
    ASSERT_EQ(rows.size(), 1u) << q;
    const Json& r = rows[0];
    SCOPED_TRACE("results?" + q + ": " + r.dump());
    EXPECT_EQ(r.value("job_id", -1LL), 1);
    EXPECT_EQ(r.value("sweep_id", -1LL), 1);
    EXPECT_EQ(r["pressure"], 2e-3);
    EXPECT_EQ(r["gamma"], 0.01);
    EXPECT_EQ(r["mu"], 0.5);
    EXPECT_EQ(r.value("seed", -1), 7);
    EXPECT_EQ(r["delta_phi"], delta_phi) << "unchanged, to the bit";
    EXPECT_EQ(r["delta_phi_err"], delta_phi_err);
    EXPECT_EQ(r["phi0"], phi0);
    EXPECT_EQ(r["storage_modulus"], storage);
    EXPECT_TRUE(r.contains("loss_modulus") && r["loss_modulus"].is_null());
    EXPECT_EQ(r.value("engine_version", ""), "0.0.1-old");
    EXPECT_EQ(r["finished_at"], 1700000002.5);
  }
  const Json j = job(api, 1);
  EXPECT_EQ(j.value("state", ""), "done") << j.dump();
  EXPECT_EQ(j["result"], old_result) << j.dump();
  EXPECT_EQ(j["params"], old_params);
  EXPECT_EQ(j["provenance"].value("git_commit", ""), "abc123") << j.dump();

  const Reply snap = api.get("/api/jobs/1/snapshot");
  EXPECT_EQ(snap.status, 404) << snap.describe();
  EXPECT_EQ(snap.is_json() ? snap.json.value("field", Json()) : Json(), "id") << snap.describe();

  const Json agg = api.get_ok("/api/results/aggregate?sweep=1");
  ASSERT_EQ(agg["groups"].size(), 1u) << agg.dump();
  EXPECT_EQ(agg["groups"][0].value("n", -1), 1);
  EXPECT_EQ(agg["groups"][0]["delta_phi"], delta_phi);
  EXPECT_EQ(agg["groups"][0]["delta_phi_err"], delta_phi_err);
  EXPECT_TRUE(agg["groups"][0]["delta_phi_sem"].is_null());
  EXPECT_TRUE(agg["groups"][0]["loss_modulus"].is_null());
  // A job of schema 1 names fewer parameters; its group carries those it has.
  EXPECT_EQ(agg["groups"][0]["params"], (Json{{"n", 64}, {"pressure", 2e-3}, {"gamma", 0.01}, {"mu", 0.5}}));
  EXPECT_EQ(agg["groups"][0].value("engine_version", ""), "0.0.1-old");
  EXPECT_EQ(agg["groups"][0]["seeds"], Json::array({7}));
  const Json s = sweep(api, 1);
  EXPECT_EQ(s.value("state", ""), "done") << s.dump();
}

// A database of a newer schema than this server knows: it refuses to start, says why, and
// leaves the file as it was.
void expect_newer_schema_refused(Child& c, const std::string& db, const std::string& before) {
  const auto status = c.wait(20s);
  if (!status) {
    c.kill_and_reap();
    FAIL() << "the server kept running on a database of schema version 99; log:\n" << c.log();
  }
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) != 0) << describe_status(*status) << "; log:\n" << c.log();
  EXPECT_NE(c.log().find("schema version"), std::string::npos) << "the message should name the schema version:\n" << c.log();
  EXPECT_NE(c.log().find("99"), std::string::npos) << c.log();
  const std::string after = read_file(db);
  EXPECT_EQ(after.size(), before.size());
  if (after != before) {
    std::string diffs;
    int shown = 0;
    for (std::size_t i = 0; i < std::min(after.size(), before.size()) && shown < 8; ++i)
      if (after[i] != before[i]) {
        diffs += " byte " + std::to_string(i) + ": " + std::to_string(static_cast<unsigned char>(before[i])) +
                 " -> " + std::to_string(static_cast<unsigned char>(after[i])) + ";";
        ++shown;
      }
    ADD_FAILURE() << "the server modified " << db << " before refusing it:" << diffs;
  }
}


// A job queued before migration 003 has no estimate; the server fills it in at start, so a
// pilot's claim rule applies to it as to new jobs.
TEST_F(FiguresData, QueuedJobsOfAnOlderDatabaseGetTheirEstimateAtStart) {
  const std::string db = dir_ / "v1-queued.sqlite";
  create_v1_database(db, {1}, "");
  const Json params = {{"n", 64}, {"frequency", 0.01}, {"transient_cycles", 1}, {"measured_cycles", 2},
                       {"samples_per_cycle", 10}, {"growth_steps", 1000}};
  {
    Db d(db);
    d.exec("INSERT INTO sweeps (id, name, priority, spec, created_at) VALUES (1, 'old', 0, '{}', 1700000000)");
    d.exec("INSERT INTO jobs (id, sweep_id, priority, identity, params, pressure, gamma, mu, seed, state,"
           " attempts, max_attempts, created_at) VALUES (1, 1, 0, 'old-queued', '" + params.dump() +
           "', 2e-3, 0.01, 1, 1, 'queued', 0, 3, 1700000000)");
  }
  Server& server = start_server({.workers = 0}, db);
  Api& api = server.api();
  const Json j = job(api, 1);
  ASSERT_TRUE(finite_number(j["estimated_s"])) << j.dump();
  const double estimate = j["estimated_s"].get<double>();
  EXPECT_GT(estimate, 0) << j.dump();
  const std::string version = api.get_ok("/api/health")["engine"]["version"];
  const Json claim = {{"worker_id", "pilot"}, {"host", "h"}, {"engine_version", version}};
  Json short_of = claim;
  short_of["remaining_s"] = estimate * 1.5 + 9;  // a second short of the rule's margin
  EXPECT_EQ(api.post("/api/worker/claim", short_of).status, 204);
  Json enough = claim;
  enough["remaining_s"] = estimate * 1.5 + 11;
  const Reply r = api.post("/api/worker/claim", enough);
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json["job"].value("id", -1), 1);
}
TEST_F(FiguresData, NewerSchemaIsRefusedAndAWalDatabaseIsLeftAlone) {
  const std::string db = dir_ / "future-wal.sqlite";
  create_v1_database(db, {1, 99}, "wal");  // WAL, as every database a server wrote
  const std::string before = read_file(db);
  ASSERT_FALSE(before.empty());
  Child& c = spawn_server_raw({"--db", db, "--port", "0", "--workers", "0", "--quiet"}, "server-future-wal");
  expect_newer_schema_refused(c, db, before);
}

TEST_F(FiguresData, NewerSchemaIsRefusedAndARollbackJournalDatabaseIsLeftAlone) {
  const std::string db = dir_ / "future.sqlite";
  create_v1_database(db, {1, 99}, "");  // SQLite's default journal mode
  const std::string before = read_file(db);
  ASSERT_FALSE(before.empty());
  Child& c = spawn_server_raw({"--db", db, "--port", "0", "--workers", "0", "--quiet"}, "server-future");
  expect_newer_schema_refused(c, db, before);
}

}  // namespace
}  // namespace svc
