#pragma once
// The change feed behind GET /api/events: a bounded ring of server-sent-event texts with
// sequence numbers. Publishers never block on readers; a reader that falls more than the
// ring's length behind skips ahead (the page re-reads the state it shows on reconnect).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dilatancy::service {

class EventHub {
 public:
  explicit EventHub(std::size_t capacity = 2000) : capacity_(capacity) {}

  void publish(const std::string& event, const nlohmann::json& data);

  // Events after `cursor` (advanced past what is returned), waiting at most `timeout_ms` for
  // the first; empty on timeout or when the hub is closed.
  std::vector<std::string> wait(std::uint64_t& cursor, int timeout_ms);
  std::uint64_t latest();

  void close();  // wakes every reader; later waits return at once
  bool closed();

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::string> ring_;
  std::uint64_t next_ = 1;  // sequence number of the next event
  std::size_t capacity_;
  bool closed_ = false;
};

}  // namespace dilatancy::service
