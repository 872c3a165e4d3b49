#pragma once
// A real dilatancy-server for the benches (service, load, cluster): started on loopback port 0
// with a fresh SQLite file in its own temporary folder, its stdout to /dev/null (its "listening
// on" line would mix with the bench's JSON); stopped with SIGTERM and its folder removed. And
// latencies collected by route from many threads.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace dilatancy::bench {

struct BenchServer {
  pid_t pid = -1;
  int port = 0;
  std::filesystem::path dir;

  // `extra`: more of the server's flags (the server's own defaults otherwise, so an older
  // server runs too).
  explicit BenchServer(const std::string& bin, const std::vector<std::string>& extra = {}) {
    char tmpl[] = "/tmp/dilatancy-bench-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    dir = tmpl;
    const std::string port_file = (dir / "port").string();
    std::vector<std::string> args{bin, "--db", database(), "--port", "0", "--port-file", port_file, "--workers", "0",
                                  "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t io;
    posix_spawn_file_actions_init(&io);
    posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
    const int rc = posix_spawn(&pid, bin.c_str(), &io, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&io);
    if (rc != 0) throw std::runtime_error("cannot start " + bin);
    for (int k = 0; k < 200 && port == 0; ++k) {  // at most 20 s
      std::ifstream f(port_file);
      if (!(f >> port)) port = 0;
      if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (port == 0) throw std::runtime_error("the server did not start");
  }
  BenchServer(const BenchServer&) = delete;
  BenchServer& operator=(const BenchServer&) = delete;
  ~BenchServer() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }

  std::string database() const { return (dir / "bench.sqlite").string(); }

  // The server's peak resident memory so far (VmHWM), in MiB; 0 when unknown.
  double peak_rss_mib() const {
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    std::string key;
    while (f >> key) {
      if (key == "VmHWM:") {
        double kib = 0;
        f >> kib;
        return kib / 1024;
      }
      f.ignore(1 << 20, '\n');
    }
    return 0;
  }

  // The database's bytes on disk, its WAL included.
  double database_bytes() const {
    double bytes = 0;
    for (const char* suffix : {"", "-wal"}) {
      std::error_code ec;
      const auto n = std::filesystem::file_size(database() + suffix, ec);
      if (!ec) bytes += static_cast<double>(n);
    }
    return bytes;
  }
};

// The nearest-rank percentile p (0–100) of ms; 0 for none.
inline double percentile_of(std::vector<double> ms, double p) {
  if (ms.empty()) return 0;
  std::sort(ms.begin(), ms.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(ms.size())));
  return ms[std::min(ms.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// Latencies by route, from many threads.
class Samples {
 public:
  void add(const std::string& route, double ms, bool ok) {
    std::lock_guard lock(mutex_);
    ms_[route].push_back(ms);
    if (!ok) ++failed_[route];
  }
  nlohmann::json summary() {
    std::lock_guard lock(mutex_);
    nlohmann::json out = nlohmann::json::object();
    for (auto& [route, v] : ms_)
      out[route] = {{"n", v.size()},
                    {"p50_ms", percentile_of(v, 50)},
                    {"p99_ms", percentile_of(v, 99)},
                    {"max_ms", percentile_of(v, 100)},
                    {"failed", failed_[route]}};
    return out;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::vector<double>> ms_;
  std::map<std::string, long long> failed_;
};

}  // namespace dilatancy::bench
