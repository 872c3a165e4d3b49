#pragma once
// Crowds of hostile or merely numerous clients for the load benchmark and the load test:
// raw loopback sockets driven by one poll() thread per crowd, so a thousand of them cost two
// threads, not a thousand.
//
//   StreamCrowd: K open GET /api/events streams (browser tabs, dashboards), each counting the
//                events it receives.
//   SlowCrowd:   S connections sending a request head one byte every `byte_every` (slowloris);
//                one the server cuts off is counted and replaced by a new one.
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace dilatancy::load {

// Raises this process's descriptor limit to at least `n` (within the hard limit); false when
// it cannot.
bool ensure_descriptors(long n);

class StreamCrowd {
 public:
  StreamCrowd(int port, int count, const std::string& path = "/api/events");
  ~StreamCrowd();
  StreamCrowd(const StreamCrowd&) = delete;
  StreamCrowd& operator=(const StreamCrowd&) = delete;

  struct Counts {
    int connecting = 0;   // no status line yet
    int streaming = 0;    // 200, still open
    int refused = 0;      // answered with a status other than 200
    int closed = 0;       // the server ended a 200 stream
    long long events = 0; // "event:" lines seen, over all streams
    std::map<int, int> statuses;       // status line -> connections
    std::vector<std::string> retry_after;  // Retry-After values of the refusals
  };
  Counts counts() const;
  // "event: NAME" lines seen per stream, for the streams still open; the minimum over them.
  long long min_events(const std::string& name) const;

 private:
  struct Conn {
    int fd = -1;
    std::string in;
    int status = 0;
    bool closed = false;
    bool head_done = false;
    std::string retry_after;
    std::map<std::string, long long> events;
  };
  void run();

  int port_;
  std::string path_;
  std::vector<Conn> conns_;
  mutable std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class SlowCrowd {
 public:
  SlowCrowd(int port, int count, std::chrono::milliseconds byte_every = std::chrono::milliseconds(1000));
  ~SlowCrowd();
  SlowCrowd(const SlowCrowd&) = delete;
  SlowCrowd& operator=(const SlowCrowd&) = delete;

  struct Counts {
    int open = 0;          // sending now
    int cut_off = 0;       // closed by the server, since the start
    int answered_408 = 0;  // of those, with a 408 first
    double longest_s = 0;  // the longest a cut-off connection lasted
  };
  Counts counts() const;

 private:
  struct Conn {
    int fd = -1;
    std::size_t sent = 0;
    bool closed = false;  // and could not be replaced
    std::string in;
    std::chrono::steady_clock::time_point opened;
  };
  void run();

  int port_;
  std::chrono::milliseconds byte_every_;
  std::vector<Conn> conns_;
  int cut_off_ = 0, answered_408_ = 0;
  double longest_s_ = 0;
  mutable std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// p-th percentile (0..100) of `ms`, nearest rank; 0 for none.
double percentile(std::vector<double> ms, double p);

}  // namespace dilatancy::load
