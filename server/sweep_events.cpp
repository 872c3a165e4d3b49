#include "sweep_events.hpp"

#include <vector>

namespace dilatancy::service {

SweepEvents::SweepEvents(std::function<void(std::int64_t)> publish, std::chrono::milliseconds period)
    : publish_(std::move(publish)), period_(period), thread_([this] { run(); }) {}

SweepEvents::~SweepEvents() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void SweepEvents::changed(std::int64_t sweep) {
  {
    std::lock_guard lock(mutex_);
    if (!marked_.insert(sweep).second) return;  // already due: it will show this change too
  }
  wake_.notify_all();
}

void SweepEvents::run() {
  using Clock = std::chrono::steady_clock;
  std::unique_lock lock(mutex_);
  while (!stop_) {
    if (marked_.empty()) {
      wake_.wait(lock, [&] { return stop_ || !marked_.empty(); });
      continue;
    }
    const auto now = Clock::now();
    std::vector<std::int64_t> due;
    auto next = Clock::time_point::max();
    for (std::int64_t id : marked_) {
      const auto it = last_.find(id);
      const auto at = it == last_.end() ? now : it->second + period_;
      if (at <= now)
        due.push_back(id);
      else if (at < next)
        next = at;
    }
    if (due.empty()) {
      wake_.wait_until(lock, next, [&] { return stop_; });
      continue;
    }
    // Unmarked before publishing: a change while the summary is computed marks the sweep again.
    for (std::int64_t id : due) {
      marked_.erase(id);
      last_[id] = now;
    }
    lock.unlock();
    for (std::int64_t id : due) publish_(id);
    lock.lock();
  }
}

}  // namespace dilatancy::service
