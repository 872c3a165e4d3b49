#include "events.hpp"

#include <unistd.h>

#include <charconv>
#include <chrono>

namespace dilatancy::service {

EventHub::EventHub(std::size_t capacity) : capacity_(capacity) {
  // Start time in ms and pid: distinct for every run of a server on one machine.
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  char text[48];
  std::snprintf(text, sizeof text, "%llx%x", static_cast<unsigned long long>(ms), static_cast<unsigned>(::getpid()));
  run_ = text;
}

void EventHub::publish(const std::string& event, const nlohmann::json& data) {
  const std::string body = "\nevent: " + event + "\ndata: " + data.dump() + "\n\n";  // outside the lock
  {
    std::lock_guard lock(mutex_);
    const std::uint64_t id = next_++;
    ring_.push_back(std::make_shared<const std::string>("id: " + id_text(id) + body));
    if (ring_.size() > capacity_) ring_.pop_front();
  }
  changed_.notify_all();
}

std::uint64_t EventHub::start(const std::optional<std::string>& last_event_id, bool& resync) {
  std::lock_guard lock(mutex_);
  const std::uint64_t newest = next_ - 1;
  resync = false;
  if (!last_event_id || last_event_id->empty()) return newest;
  const std::string& id = *last_event_id;
  const std::size_t dash = id.rfind('-');
  std::uint64_t seq = 0;
  bool ours = dash != std::string::npos && id.compare(0, dash, run_) == 0;
  if (ours) {
    const auto [end, ec] = std::from_chars(id.data() + dash + 1, id.data() + id.size(), seq);
    ours = ec == std::errc() && end == id.data() + id.size() && seq <= newest;
  }
  const std::uint64_t oldest_kept = next_ - ring_.size();  // the reader needs seq + 1 onwards
  if (!ours || seq + 1 < oldest_kept) {
    resync = true;
    return newest;
  }
  return seq;
}

EventBatch EventHub::wait(std::uint64_t& cursor, int timeout_ms) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return closed_ || next_ - 1 > cursor; });
  EventBatch out;
  if (closed_) return out;
  const std::uint64_t first = next_ - ring_.size();  // sequence number of ring_.front()
  if (cursor + 1 < first) {  // what it missed is gone: it reloads, and goes on from the newest
    out.resync = true;
    cursor = next_ - 1;
    return out;
  }
  for (std::uint64_t k = cursor + 1; k < next_; ++k) out.events.push_back(ring_[k - first]);
  cursor = next_ - 1;
  return out;
}

std::string EventHub::resync_event(const std::string& reason, std::uint64_t cursor) const {
  const nlohmann::json data = {{"reason", reason}};
  return "id: " + id_text(cursor) + "\nevent: resync\ndata: " + data.dump() + "\n\n";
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
