// dilatancy-load-bench: does worker traffic wait behind browsers and hostile clients? A real
// dilatancy-server on loopback with a fresh SQLite file; stand-in workers (threads that claim,
// heartbeat and report a fixed result, so the figures are the service's own cost) and a
// reader at a fixed rate of GET /api/results and /api/health; measured first quiet, then with
// K open event streams and S slowloris connections (one byte a second). Prints one JSON
// object with p50/p99/max in ms per route and phase.
//
//   dilatancy-load-bench [--server-bin PATH] [--streams 500] [--slow 200] [--workers 2]
//                        [--rate 50] [--seconds 10] [--heartbeats 3]
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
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
#include "load_clients.hpp"

namespace {

namespace cl = dilatancy::command_line;
namespace fs = std::filesystem;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

using dilatancy::bench::BenchServer;
using dilatancy::bench::Samples;

struct Config {
  std::string server_bin;
  int streams = 500, slow = 200, workers = 2, heartbeats = 3;
  double rate = 50, seconds = 10;
};

// Stand-in workers and the reader for `seconds`; their latencies.
Json measure(const Config& cfg, int port) {
  Samples samples;
  std::atomic<bool> stop{false};
  const Json result = dilatancy::bench::stand_in_result();
  const Json provenance = dilatancy::bench::stand_in_provenance();
  std::vector<std::thread> threads;
  for (int w = 0; w < cfg.workers; ++w)
    threads.emplace_back([&, w] {
      httplib::Client c("127.0.0.1", port);
      c.set_tcp_nodelay(true);  // as the worker: no 40 ms wait for a delayed ACK between head and body
      c.set_connection_timeout(30);
      c.set_read_timeout(30);
      const std::string id = "bench-" + std::to_string(w);
      auto timed = [&](const std::string& route, const std::string& path, const Json& body) -> httplib::Result {
        const auto t = Clock::now();
        auto r = c.Post(path, body.dump(), "application/json");
        samples.add(route, ms_since(t), r && r->status < 300);
        return r;
      };
      while (!stop) {
        auto r = timed("claim", "/api/worker/claim",
                       {{"worker_id", id}, {"host", "bench"}, {"engine_version", dilatancy::build_info().version}});
        if (!r || r->status != 200) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        const Json job = Json::parse(r->body)["job"];
        const std::string base = "/api/worker/jobs/" + job["id"].dump();
        for (int h = 0; h < cfg.heartbeats && !stop; ++h)
          timed("heartbeat", base + "/heartbeat",
                {{"worker_id", id}, {"attempt", job["attempt"]}, {"progress", {{"fraction", (h + 1.0) / (cfg.heartbeats + 1)}}}});
        timed("result", base + "/result",
              {{"worker_id", id}, {"attempt", job["attempt"]}, {"result", result}, {"provenance", provenance}});
      }
    });
  threads.emplace_back([&] {
    httplib::Client c("127.0.0.1", port);
    c.set_tcp_nodelay(true);
    c.set_connection_timeout(30);
    c.set_read_timeout(30);
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg.rate));
    auto next = Clock::now();
    for (long long k = 0; !stop; ++k) {
      std::this_thread::sleep_until(next);
      next += period;
      const bool health = k % 2 == 1;
      const auto t = Clock::now();
      auto r = c.Get(health ? "/api/health" : "/api/results?limit=100");
      samples.add(health ? "get_health" : "get_results", ms_since(t), r && r->status == 200);
    }
  });
  std::this_thread::sleep_for(std::chrono::duration<double>(cfg.seconds));
  stop = true;
  for (auto& t : threads) t.join();
  return samples.summary();
}

// Reads the line into `cfg`; false (after printing the help) when --help was asked.
bool parse(Config& cfg, int argc, char** argv) {
  CLI::App app(
      "Worker routes' latency under event streams and slowloris connections, against a real "
      "dilatancy-server on loopback with a fresh SQLite file. Prints one JSON object.",
      "dilatancy-load-bench");
  cl::configure(app,
                "dilatancy-load-bench [--server-bin PATH] [--streams 500] [--slow 200] [--workers 2]\n"
                "                            [--rate 50] [--seconds 10] [--heartbeats 3]");
  app.add_option("--server-bin", cfg.server_bin, "the dilatancy-server to run (default: beside this program)")
      ->check(cl::file_name())
      ->type_name("PATH");
  cl::add_number(app, "--streams", cfg.streams, {.min = 0, .max = 65536, .integer = true}, "open event streams");
  cl::add_number(app, "--slow", cfg.slow, {.min = 0, .max = 65536, .integer = true},
                 "slowloris connections (one byte a second)");
  cl::add_number(app, "--workers", cfg.workers, {.min = 1, .max = 1024, .integer = true}, "stand-in workers");
  cl::add_number(app, "--heartbeats", cfg.heartbeats, {.min = 0, .max = 1000, .integer = true},
                 "heartbeats per job");
  cl::add_number(app, "--rate", cfg.rate, {.min = 0, .max = 1e6, .min_exclusive = true},
                 "the reader's requests per second");
  cl::add_number(app, "--seconds", cfg.seconds, {.min = 0, .max = 86400, .min_exclusive = true, .what = "a number of seconds"},
                 "length of each phase");
  const cl::Parsed parsed = cl::parse(app, argc, argv);
  if (parsed.help) std::fputs(parsed.help_text.c_str(), stdout);
  return !parsed.help;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.server_bin = (fs::read_symlink("/proc/self/exe").parent_path() / "dilatancy-server").string();
  try {
    if (!parse(cfg, argc, argv)) return 0;
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-load-bench: %s\n", e.what());
    return 2;
  }
  try {
    BenchServer server(cfg.server_bin);
    httplib::Client c("127.0.0.1", server.port);
    // Far more jobs than the run can finish: the workers never run dry.
    const Json sweep = {{"name", "load-bench"},
                        {"pressure", {{"log", {2e-5, 2e-3, 10}}}},
                        {"gamma", {{"log", {1e-6, 1.0, 2000}}}},
                        {"mu", {0.5}},
                        {"preset", "draft"}};
    auto r = c.Post("/api/sweeps", sweep.dump(), "application/json");
    if (!r || r->status != 201) throw std::runtime_error("cannot submit the sweep");

    Json out = {{"engine", dilatancy::build_info().version},
                {"streams", cfg.streams},
                {"slow", cfg.slow},
                {"workers", cfg.workers},
                {"rate_per_s", cfg.rate},
                {"seconds_per_phase", cfg.seconds},
                {"heartbeats_per_job", cfg.heartbeats}};
    out["quiet"] = measure(cfg, server.port);
    {
      dilatancy::load::StreamCrowd streams(server.port, cfg.streams);
      dilatancy::load::SlowCrowd slow(server.port, cfg.slow);
      for (int k = 0; k < 100 && streams.counts().connecting > 0; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      out["loaded"] = measure(cfg, server.port);
      const auto sc = streams.counts();
      const auto lc = slow.counts();
      out["crowd"] = {{"streams_open", sc.streaming},
                      {"streams_refused", sc.refused},
                      {"stream_events_received", sc.events},
                      {"slow_open", lc.open},
                      {"slow_cut_off", lc.cut_off},
                      {"slow_answered_408", lc.answered_408}};
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-load-bench: %s\n", e.what());
    return 1;
  }
}
