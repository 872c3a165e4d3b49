#include "delivery.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "backoff.hpp"
#include "stop_signal.hpp"

namespace dilatancy::worker {

namespace {

constexpr int kTriesAfterStop = 2;
constexpr auto kPauseAfterStop = std::chrono::milliseconds(200);
constexpr Timeouts kTimeoutsAfterStop{1, 2};  // whoever sent SIGTERM will not wait long

}  // namespace

Delivery deliver(ServerClient& client, const ClaimedJob& job, std::string_view route,
                 const nlohmann::json& fields, double max_backoff_s, const Log& log) {
  const std::string what = std::string(route) + " of job " + job.id;
  Backoff backoff(std::min(0.5, max_backoff_s), max_backoff_s);  // with jitter: backoff.hpp
  int tries = 0, tries_after_stop = 0;
  std::unique_ptr<ServerClient> quick;  // made on the first try after a stop
  while (true) {
    const bool stopping = stop_requested();
    if (stopping && !quick) quick = std::make_unique<ServerClient>(client.connection(), kTimeoutsAfterStop);
    const Reply r = (stopping ? *quick : client).post_job(job, route, fields);
    if (stopping) ++tries_after_stop;
    ++tries;
    if (r.ok()) {
      if (tries > 1) log.info(what + " delivered after " + std::to_string(tries) + " tries");
      return Delivery::delivered;
    }
    if (r.status == 401) {
      log.error(what + " refused, token rejected (" + r.describe() + ")");
      return Delivery::unauthorized;
    }
    if (!r.transient()) {
      log.error(what + " refused and dropped (" + r.describe() + ")");
      return Delivery::dropped;
    }
    if (stop_requested()) {
      if (tries_after_stop >= kTriesAfterStop) {
        log.error(what + " not delivered before exit (" + r.describe() + ")");
        return Delivery::abandoned;
      }
      log.info(what + " failed (" + r.describe() + "); stopping, trying again");
      std::this_thread::sleep_for(kPauseAfterStop);
      continue;
    }
    const double delay = backoff.next();
    log.info(what + " failed (" + r.describe() + "); retry in " + format_seconds(delay) + " s");
    sleep_unless_stopped(delay);  // a stop cuts the wait short and switches to the quick tries
  }
}

}  // namespace dilatancy::worker
