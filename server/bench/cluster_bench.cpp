// dilatancy-cluster-bench: one server for a whole cluster (issue 33), played on loopback. A real
// dilatancy-server with a fresh SQLite file; N stand-in workers (threads that claim, heartbeat
// every lease/3 with progress, and after a drawn job time report a result — or a retryable
// failure, or nothing at all, so that the lease expires); a sweep of J jobs; V viewers on the
// event stream, polling the sweep view and paging GET /api/results. Runs until every job is
// final or --max-s. Prints one JSON object: p50/p99/max per route, results stored per second
// (overall and the best second), the server's peak RSS and the database's bytes per job; and
// checks at the end that every job is done with exactly one stored result (exit 1 if not).
//
//   dilatancy-cluster-bench [--server-bin PATH] [--workers 1000] [--jobs 100000] [--viewers 500]
//                           [--lease-s 3] [--job-s 2] [--fail 0.01] [--expire 0.002]
//                           [--idle-s 1] [--poll-s 5] [--results-rate 5] [--max-s 900]
//                           [--page server/bench/page_open.mjs]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "bench_server.hpp"
#include "command_line.hpp"
#include "dilatancy/version.hpp"
#include "flag_values.hpp"
#include "load_clients.hpp"
#include "stand_in.hpp"

namespace {

namespace cl = dilatancy::command_line;
namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using dilatancy::bench::BenchServer;
using dilatancy::bench::Samples;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double s_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Config {
  std::string server_bin;
  std::string page;  // page_open.mjs: the sweep view opened in Chromium half-way through
  int workers = 1000, jobs = 100000, viewers = 500;
  double lease_s = 3, job_s = 2, fail = 0.01, expire = 0.002, poll_s = 5, results_rate = 5, max_s = 900;
  double idle_s = 1;  // a worker's wait after a claim found nothing (dilatancy-worker --poll-s)
};

struct Shared {
  Shared(const Config& c, int p) : cfg(c), port(p) {}
  const Config& cfg;
  int port;
  Samples samples;
  std::atomic<bool> stop{false};
  std::atomic<long long> reported{0}, failures{0}, abandoned{0}, lost{0};
};

std::unique_ptr<httplib::Client> client(int port) {
  auto c = std::make_unique<httplib::Client>("127.0.0.1", port);
  c->set_tcp_nodelay(true);  // as the worker: no delayed-ACK wait between head and body
  c->set_connection_timeout(30);
  c->set_read_timeout(60);
  c->set_write_timeout(60);
  return c;
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// One stand-in worker: a connection per request, as dilatancy-worker does.
void work(Shared& sh, int w) {
  const Config& cfg = sh.cfg;
  auto c = client(sh.port);
  std::mt19937_64 rng(static_cast<std::uint64_t>(w) * 7919 + 1);
  std::uniform_real_distribution<double> u(0, 1);
  const std::string id = "cluster-" + std::to_string(w);
  const Json result = dilatancy::bench::stand_in_result(), provenance = dilatancy::bench::stand_in_provenance();
  const auto post = [&](const std::string& route, const std::string& path, const Json& body) {
    const auto t = Clock::now();
    auto r = c->Post(path, body.dump(), "application/json");
    sh.samples.add(route, ms_since(t), r && r->status < 300);
    return r;
  };
  sleep_s(u(rng) * cfg.lease_s / 3);  // not all at once
  while (!sh.stop) {
    auto r = post("claim", "/api/worker/claim",
                  {{"worker_id", id}, {"host", "cluster-bench"}, {"engine_version", dilatancy::build_info().version}});
    if (!r || r->status != 200) {
      sleep_s(cfg.idle_s * (0.8 + 0.4 * u(rng)));  // none queued now: dilatancy-worker --poll-s
      continue;
    }
    const Json job = Json::parse(r->body)["job"];
    const std::string base = "/api/worker/jobs/" + job["id"].dump();
    const double run_s = cfg.job_s * (0.5 + u(rng)), heartbeat_s = cfg.lease_s / 3;
    const double fate = u(rng);
    const auto started = Clock::now();
    bool keep = true;
    while (keep && !sh.stop && s_since(started) + heartbeat_s < run_s) {
      sleep_s(heartbeat_s);
      const double f = s_since(started) / run_s;
      auto h = post("heartbeat", base + "/heartbeat",
                    {{"worker_id", id}, {"attempt", job["attempt"]}, {"progress", {{"fraction", f}, {"phase", "shear"}}}});
      keep = h && h->status == 200 && Json::parse(h->body).value("continue", false);
    }
    if (!keep) {
      ++sh.lost;
      continue;
    }
    sleep_s(std::max(0.0, run_s - s_since(started)));
    if (sh.stop) break;
    if (fate < cfg.fail) {
      post("failure", base + "/failure",
           {{"worker_id", id}, {"attempt", job["attempt"]}, {"error", {{"error", "stand-in failure"}, {"kind", "error"}}},
            {"retryable", true}});
      ++sh.failures;
    } else if (fate < cfg.fail + cfg.expire) {
      ++sh.abandoned;  // the worker vanished: its lease runs out and the job goes back
    } else {
      auto rr = post("result", base + "/result",
                     {{"worker_id", id}, {"attempt", job["attempt"]}, {"result", result}, {"provenance", provenance}});
      if (rr && rr->status == 200) ++sh.reported;
    }
  }
}

// Viewers polling: the sweep view at V / poll_s requests a second, and results pages.
void poll(Shared& sh, double rate, const std::string& route, const std::function<std::string(std::mt19937_64&)>& path) {
  if (rate <= 0) return;
  auto c = client(sh.port);
  c->set_keep_alive(true);  // a browser keeps its connection
  std::mt19937_64 rng(std::hash<std::string>()(route));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  while (!sh.stop) {
    std::this_thread::sleep_until(next);
    next += period;
    if (Clock::now() > next + 10 * period) next = Clock::now();  // behind: do not burst to catch up
    const auto t = Clock::now();
    auto r = c->Get(path(rng));
    sh.samples.add(route, ms_since(t), r && r->status == 200);
  }
}

bool parse(Config& cfg, int argc, char** argv) {
  CLI::App app(
      "One server for a whole cluster, on loopback: N stand-in workers, a sweep of J jobs, V viewers. "
      "Prints one JSON object; exit 1 when a job was lost or stored twice.",
      "dilatancy-cluster-bench");
  cl::configure(app,
                "dilatancy-cluster-bench [--server-bin PATH] [--workers 1000] [--jobs 100000] [--viewers 500]\n"
                "                               [--lease-s 3] [--job-s 2] [--fail 0.01] [--expire 0.002]\n"
                "                               [--idle-s 1] [--poll-s 5] [--results-rate 5] [--max-s 900]");
  app.add_option("--server-bin", cfg.server_bin, "the dilatancy-server to run (default: beside this program)")
      ->check(cl::file_name())
      ->type_name("PATH");
  app.add_option("--page", cfg.page,
                 "server/bench/page_open.mjs: open the sweep view in Chromium (node, playwright-core) once half "
                 "the jobs are done, and time it")
      ->check(cl::file_name())
      ->type_name("SCRIPT");
  cl::add_number(app, "--workers", cfg.workers, {.min = 1, .max = 5000, .integer = true}, "stand-in workers");
  cl::add_number(app, "--jobs", cfg.jobs, {.min = 10, .max = 1000000, .integer = true},
                 "jobs in the sweep, a multiple of 10 (10 pressures)");
  cl::add_number(app, "--viewers", cfg.viewers, {.min = 0, .max = 5000, .integer = true},
                 "viewers: each an open event stream and a poll of the sweep view every --poll-s");
  cl::add_number(app, "--lease-s", cfg.lease_s, {.min = 1, .max = 3600, .what = "a number of seconds"},
                 "the server's lease; workers heartbeat every lease/3");
  cl::add_number(app, "--job-s", cfg.job_s, {.min = 0, .max = 3600, .what = "a number of seconds"},
                 "a job's mean time (drawn uniformly in [0.5, 1.5] times it)");
  cl::add_number(app, "--fail", cfg.fail, {.min = 0, .max = 0.5}, "the fraction of attempts reported as a retryable failure");
  cl::add_number(app, "--expire", cfg.expire, {.min = 0, .max = 0.5},
                 "the fraction of attempts a worker abandons without a word (the lease expires)");
  cl::add_number(app, "--idle-s", cfg.idle_s, {.min = 0.01, .max = 3600, .what = "a number of seconds"},
                 "a worker's wait after a claim found nothing (dilatancy-worker --poll-s; drawn in [0.8, 1.2] times it)");
  cl::add_number(app, "--poll-s", cfg.poll_s, {.min = 0.1, .max = 3600, .what = "a number of seconds"},
                 "each viewer's period of GET /api/sweeps/{id}");
  cl::add_number(app, "--results-rate", cfg.results_rate, {.min = 0, .max = 10000},
                 "GET /api/results pages a second, over all viewers");
  cl::add_number(app, "--max-s", cfg.max_s, {.min = 1, .max = 86400, .what = "a number of seconds"},
                 "stop then even if jobs are left (reported as not final)");
  const cl::Parsed parsed = cl::parse(app, argc, argv);
  if (parsed.help) std::fputs(parsed.help_text.c_str(), stdout);
  if (!parsed.help && cfg.jobs % 10 != 0) throw cl::UsageError("--jobs: must be a multiple of 10, got " + std::to_string(cfg.jobs));
  return !parsed.help;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.server_bin = (fs::read_symlink("/proc/self/exe").parent_path() / "dilatancy-server").string();
  try {
    if (!parse(cfg, argc, argv)) return 0;
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-cluster-bench: %s\n", e.what());
    return 2;
  }
  try {
    if (!dilatancy::load::ensure_descriptors(cfg.workers + cfg.viewers + 1024L))
      throw std::runtime_error("cannot open enough descriptors (ulimit -n)");
    std::vector<std::string> flags{"--lease-s", std::to_string(cfg.lease_s), "--max-attempts", "100"};
    BenchServer server(cfg.server_bin, flags);
    auto c = client(server.port);
    const Json sweep = {{"name", "cluster-bench"},
                        {"pressure", {{"log", {2e-5, 2e-3, 10}}}},
                        {"gamma", {{"log", {1e-6, 1.0, cfg.jobs / 10}}}},
                        {"mu", {0.5}},
                        {"preset", "draft"}};
    auto t0 = Clock::now();
    auto r = c->Post("/api/sweeps", sweep.dump(), "application/json");
    if (!r || r->status != 201) throw std::runtime_error("cannot submit the sweep: " + (r ? r->body : std::string("no answer")));
    const double submit_s = s_since(t0);
    const Json created = Json::parse(r->body);
    const long long sweep_id = created["id"].get<long long>(), jobs = created["jobs"].get<long long>();
    const std::string view = "/api/sweeps/" + std::to_string(sweep_id);

    Shared sh(cfg, server.port);
    dilatancy::load::StreamCrowd streams(server.port, cfg.viewers);
    std::vector<std::thread> threads;
    const auto started = Clock::now();
    for (int w = 0; w < cfg.workers; ++w) threads.emplace_back(work, std::ref(sh), w);
    threads.emplace_back(poll, std::ref(sh), cfg.viewers / cfg.poll_s, "sweep_view",
                         [&](std::mt19937_64&) { return view; });
    threads.emplace_back(poll, std::ref(sh), cfg.results_rate, "results_page", [&](std::mt19937_64& rng) {
      const long long pages = std::max(1LL, jobs / 100);
      return "/api/results?sweep=" + std::to_string(sweep_id) + "&limit=100&offset=" +
             std::to_string(100 * static_cast<long long>(rng() % static_cast<std::uint64_t>(pages)));
    });

    // Every second: the sweep's counts, from its own view (a monitor, not a measured viewer).
    // Half-way: one viewer opens the page (its own process: node and Chromium).
    std::string page_line;
    std::thread page_viewer;
    const auto open_page = [&] {
      const std::string command = "node " + cfg.page + " " + std::to_string(server.port) + " " + std::to_string(sweep_id) + " 2>&1";
      if (FILE* p = popen(command.c_str(), "r")) {
        char buf[4096];
        while (fgets(buf, sizeof buf, p)) page_line += buf;
        pclose(p);
      }
    };
    auto monitor = client(server.port);
    long long done = 0, final_jobs = 0, best_per_s = 0, first_done_at_ms = -1;
    double last_done_s = 0;
    Json counts;
    while (s_since(started) < cfg.max_s) {
      sleep_s(1);
      auto m = monitor->Get(view);
      if (!m || m->status != 200) continue;
      counts = Json::parse(m->body)["counts"];
      const long long now_done = counts.value("done", 0LL);
      best_per_s = std::max(best_per_s, now_done - done);
      if (now_done > done) last_done_s = s_since(started);
      if (first_done_at_ms < 0 && now_done > 0) first_done_at_ms = static_cast<long long>(1000 * s_since(started));
      done = now_done;
      if (!cfg.page.empty() && !page_viewer.joinable() && done * 2 >= jobs) page_viewer = std::thread(open_page);
      final_jobs = done + counts.value("failed", 0LL) + counts.value("cancelled", 0LL);
      if (final_jobs >= jobs) break;
    }
    const double elapsed_s = s_since(started);
    if (page_viewer.joinable()) page_viewer.join();
    sh.stop = true;
    for (auto& t : threads) t.join();
    Json page = nullptr;
    if (!page_line.empty()) {
      page = Json::parse(page_line.substr(page_line.rfind('{')), nullptr, false);
      if (page.is_discarded()) page = page_line;  // what it said instead
    }
    const auto sc = streams.counts();

    // Exactly once: every job done, one stored result per job's identity, as many as jobs.
    const Json stored = Json::parse(c->Get("/api/results?sweep=" + std::to_string(sweep_id) + "&limit=1")->body);
    const long long results_total = stored["total"].get<long long>();
    const bool exactly_once = done == jobs && results_total == jobs;
    const Json out = {
        {"engine", dilatancy::build_info().version},
        {"workers", cfg.workers},
        {"jobs", jobs},
        {"viewers", cfg.viewers},
        {"lease_s", cfg.lease_s},
        {"job_s", cfg.job_s},
        {"submit_s", submit_s},
        {"elapsed_s", elapsed_s},
        {"counts", counts},
        {"results_stored", results_total},
        {"results_per_s", last_done_s > 0 ? static_cast<double>(done) / last_done_s : 0.0},
        {"best_second_results", best_per_s},
        {"reported", sh.reported.load()},
        {"failures_reported", sh.failures.load()},
        {"abandoned", sh.abandoned.load()},
        {"lost_leases", sh.lost.load()},
        {"routes", sh.samples.summary()},
        {"streams", {{"open", sc.streaming}, {"refused", sc.refused}, {"events", sc.events}}},
        {"server_peak_rss_mib", server.peak_rss_mib()},
        {"database_bytes_per_job", server.database_bytes() / static_cast<double>(jobs)},
        {"page", page},
        {"exactly_once", exactly_once}};
    std::printf("%s\n", out.dump(2).c_str());
    if (!exactly_once) {
      std::fprintf(stderr, "dilatancy-cluster-bench: %lld of %lld jobs done, %lld results stored%s\n", done, jobs,
                   results_total, elapsed_s >= cfg.max_s ? " (stopped at --max-s)" : "");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-cluster-bench: %s\n", e.what());
    return 1;
  }
}
