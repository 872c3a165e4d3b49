#pragma once
// A sweep's "sweep" event (its summary: counts, progress, ETA) published at most once every
// `period` per sweep, from a thread of its own (issue 33): a change marks the sweep, the thread
// publishes the marked ones when their period is up, the last state always last. A thousand
// workers' heartbeats no longer each compute a summary on the request's thread; viewers see a
// sweep's state at most `period` late.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace dilatancy::service {

inline constexpr std::chrono::milliseconds kSweepEventPeriod{250};

class SweepEvents {
 public:
  // `publish(id)` computes and publishes the sweep's event (errors are its own to handle).
  explicit SweepEvents(std::function<void(std::int64_t)> publish,
                       std::chrono::milliseconds period = kSweepEventPeriod);
  ~SweepEvents();  // stops the thread; marks not yet published are dropped
  SweepEvents(const SweepEvents&) = delete;
  SweepEvents& operator=(const SweepEvents&) = delete;

  void changed(std::int64_t sweep);  // never blocks on the publishing

 private:
  void run();

  std::function<void(std::int64_t)> publish_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::set<std::int64_t> marked_;
  std::map<std::int64_t, std::chrono::steady_clock::time_point> last_;  // when each was published
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace dilatancy::service
