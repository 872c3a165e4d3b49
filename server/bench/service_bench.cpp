// dilatancy-service-bench: how fast the sweep service's queue and queries are, measured against
// a real dilatancy-server on loopback with a fresh SQLite file (synchronous=FULL, as in use).
// Jobs are completed by a trivial engine stand-in (a fixed result), so the figures are the
// service's own cost. Prints one JSON object.
//
//   dilatancy-service-bench [--server-bin PATH] [--jobs 10000] [--load-s 3] [--load-threads 4]
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "command_line.hpp"
#include "dilatancy/version.hpp"
#include "bench_server.hpp"
#include "stand_in.hpp"
#include "flag_values.hpp"

namespace {

namespace cl = dilatancy::command_line;
namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using dilatancy::bench::BenchServer;

Json post(httplib::Client& c, const std::string& path, const Json& body, int expect) {
  auto r = c.Post(path, body.dump(), "application/json");
  if (!r || r->status != expect)
    throw std::runtime_error("POST " + path + " answered " + (r ? std::to_string(r->status) + " " + r->body : "nothing"));
  return r->body.empty() ? Json() : Json::parse(r->body);
}

Json get(httplib::Client& c, const std::string& path) {
  auto r = c.Get(path);
  if (!r || r->status != 200) throw std::runtime_error("GET " + path + " failed");
  return Json::parse(r->body);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string server_bin = (fs::read_symlink("/proc/self/exe").parent_path() / "dilatancy-server").string();
  int jobs = 10000, load_threads = 4;
  double load_s = 3;
  try {
    CLI::App app(
        "How fast the sweep service's queue and queries are, against a real dilatancy-server on "
        "loopback with a fresh SQLite file; jobs are completed by a trivial engine stand-in. Prints "
        "one JSON object.",
        "dilatancy-service-bench");
    cl::configure(app, "dilatancy-service-bench [--server-bin PATH] [--jobs 10000] [--load-s 3] [--load-threads 4]");
    app.add_option("--server-bin", server_bin, "the dilatancy-server to run (default: beside this program)")
        ->check(cl::file_name())
        ->type_name("PATH");
    cl::add_number(app, "--jobs", jobs, {.min = 10, .max = 100000, .integer = true},
                   "jobs in the sweep, a multiple of 10 (10 pressures)");
    cl::add_number(app, "--load-s", load_s, {.min = 0, .max = 86400, .min_exclusive = true, .what = "a number of seconds"},
                   "length of the query load");
    cl::add_number(app, "--load-threads", load_threads, {.min = 1, .max = 1024, .integer = true},
                   "client threads of the query load");
    const cl::Parsed parsed = cl::parse(app, argc, argv);
    if (parsed.help) {
      std::fputs(parsed.help_text.c_str(), stdout);
      return 0;
    }
    if (jobs % 10 != 0) throw cl::UsageError("--jobs: must be a multiple of 10, got " + std::to_string(jobs));
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-service-bench: %s\n", e.what());
    return 2;
  }
  try {
    BenchServer server(server_bin);
    httplib::Client c("127.0.0.1", server.port);
    c.set_read_timeout(120);
    Json out = {{"jobs", jobs}, {"engine", dilatancy::build_info().version}};

    // 1. Submit: one sweep of `jobs` jobs (10 pressures × jobs/10 strain amplitudes).
    Json sweep = {{"name", "bench"},
                  {"pressure", {{"log", {2e-5, 2e-3, 10}}}},
                  {"gamma", {{"log", {1e-6, 1.0, jobs / 10}}}},
                  {"mu", {0.5}},
                  {"preset", "draft"}};
    auto t0 = Clock::now();
    const Json created = post(c, "/api/sweeps", sweep, 201);
    out["submit_s"] = seconds_since(t0);
    if (created["jobs"] != jobs) throw std::runtime_error("the sweep has " + created["jobs"].dump() + " jobs");

    // 2. Claim and complete every job, one worker on one keep-alive connection.
    const Json result = dilatancy::bench::stand_in_result();
    const Json provenance = dilatancy::bench::stand_in_provenance();
    std::vector<double> claim_ms, report_ms;
    t0 = Clock::now();
    for (int k = 0; k < jobs; ++k) {
      auto t = Clock::now();
      const Json claim = post(c, "/api/worker/claim", {{"worker_id", "bench"}, {"host", "bench"}, {"engine_version", dilatancy::build_info().version}}, 200);
      claim_ms.push_back(1e3 * seconds_since(t));
      const auto id = claim["job"]["id"].get<long long>();
      t = Clock::now();
      post(c, "/api/worker/jobs/" + std::to_string(id) + "/result",
           {{"worker_id", "bench"}, {"attempt", claim["job"]["attempt"]}, {"result", result}, {"provenance", provenance}}, 200);
      report_ms.push_back(1e3 * seconds_since(t));
    }
    const double complete_s = seconds_since(t0);
    out["claim_and_complete_s"] = complete_s;
    out["jobs_per_s"] = jobs / complete_s;
    out["claim_ms_median"] = median(claim_ms);
    out["report_ms_median"] = median(report_ms);
    const Json done = get(c, "/api/sweeps/" + created["id"].dump());
    if (done["counts"]["done"] != jobs) throw std::runtime_error("not every job is done: " + done["counts"].dump());

    // 3. Query every result: pages of 1000, one page of all, and the CSV.
    t0 = Clock::now();
    long long rows = 0;
    for (int offset = 0; offset < jobs; offset += 1000)
      rows += static_cast<long long>(get(c, "/api/results?limit=1000&offset=" + std::to_string(offset))["results"].size());
    out["query_pages_of_1000_s"] = seconds_since(t0);
    t0 = Clock::now();
    rows = static_cast<long long>(get(c, "/api/results?limit=10000")["results"].size());
    out["query_one_page_s"] = seconds_since(t0);
    out["query_rows"] = rows;
    t0 = Clock::now();
    auto csv = c.Get("/api/results.csv");
    out["csv_s"] = seconds_since(t0);
    out["csv_bytes"] = csv ? csv->body.size() : 0;

    // 4. Requests per second of GET /api/results (a page of 100 filtered by pressure) from
    //    this process's threads, each on its own keep-alive connection.
    std::atomic<long long> requests{0}, failures{0};
    std::vector<std::thread> threads;
    const auto load_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(load_s));
    for (int t = 0; t < load_threads; ++t)
      threads.emplace_back([&] {
        httplib::Client lc("127.0.0.1", server.port);
        while (Clock::now() < load_until) {
          auto r = lc.Get("/api/results?limit=100&pressure=2e-3");
          if (r && r->status == 200) ++requests;
          else ++failures;
        }
      });
    for (auto& t : threads) t.join();
    out["results_requests_per_s"] = static_cast<double>(requests) / load_s;
    out["load_threads"] = load_threads;
    out["load_failures"] = failures.load();
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-service-bench: %s\n", e.what());
    return 1;
  }
}
