#pragma once
// The change feed behind GET /api/events: a bounded ring of server-sent-event texts with
// sequence numbers. Publishers never block on readers. Event ids are "RUN-SEQ": RUN names
// this server process, so a reader coming back after a restart is told to resync rather than
// resumed at a number that now means another event.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dilatancy::service {

// An event's text, shared by the ring and every reader's batch: a thousand streams copy a
// pointer each, not the text (issue 33).
using EventText = std::shared_ptr<const std::string>;

struct EventBatch {
  std::vector<EventText> events;  // SSE texts, each ending in a blank line
  bool resync = false;              // events were missed: the reader must reload its state
};

class EventHub {
 public:
  explicit EventHub(std::size_t capacity = 2000);

  void publish(const std::string& event, const nlohmann::json& data);

  // Where a reader starts: after the event `last_event_id` names when it is still in the
  // ring (a replay), else at the newest event with `resync` set (an id from another run, or
  // one too old). Without an id: at the newest event, nothing missed.
  std::uint64_t start(const std::optional<std::string>& last_event_id, bool& resync);

  // Events after `cursor` (advanced past what is returned), waiting at most `timeout_ms` for
  // the first; empty on timeout or when the hub is closed. A reader that fell more than the
  // ring's length behind gets `resync` instead, and its cursor moves to the newest event.
  EventBatch wait(std::uint64_t& cursor, int timeout_ms);

  // The "resync" event a reader is sent when it missed events; its id is the cursor's.
  std::string resync_event(const std::string& reason, std::uint64_t cursor) const;

  std::size_t capacity() const { return capacity_; }
  const std::string& run() const { return run_; }

  void close();  // wakes every reader; later waits return at once
  bool closed();

 private:
  std::string id_text(std::uint64_t seq) const { return run_ + "-" + std::to_string(seq); }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<EventText> ring_;
  std::uint64_t next_ = 1;  // sequence number of the next event
  std::size_t capacity_;
  std::string run_;
  bool closed_ = false;
};

}  // namespace dilatancy::service
