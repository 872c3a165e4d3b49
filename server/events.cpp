#include "events.hpp"

#include <chrono>

namespace dilatancy::service {

void EventHub::publish(const std::string& event, const nlohmann::json& data) {
  {
    std::lock_guard lock(mutex_);
    const std::uint64_t id = next_++;
    ring_.push_back("id: " + std::to_string(id) + "\nevent: " + event + "\ndata: " + data.dump() + "\n\n");
    if (ring_.size() > capacity_) ring_.pop_front();
  }
  changed_.notify_all();
}

std::vector<std::string> EventHub::wait(std::uint64_t& cursor, int timeout_ms) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                    [&] { return closed_ || next_ - 1 > cursor; });
  std::vector<std::string> out;
  if (closed_) return out;
  const std::uint64_t first = next_ - ring_.size();  // sequence number of ring_.front()
  if (cursor + 1 < first) cursor = first - 1;
  for (std::uint64_t k = cursor + 1; k < next_; ++k) out.push_back(ring_[k - first]);
  cursor = next_ - 1;
  return out;
}

std::uint64_t EventHub::latest() {
  std::lock_guard lock(mutex_);
  return next_ - 1;
}

void EventHub::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool EventHub::closed() {
  std::lock_guard lock(mutex_);
  return closed_;
}

}  // namespace dilatancy::service
