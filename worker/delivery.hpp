#pragma once
// Delivering a job's report (its result or its failure). A finished result is worth more than
// anything the worker could start next, so while the server is unreachable or failing (5xx)
// the report is retried with exponential backoff and jitter (backoff.hpp), forever, before
// anything else is claimed.
#include <string_view>

#include <nlohmann/json.hpp>

#include "log.hpp"
#include "server_client.hpp"

namespace dilatancy::worker {

enum class Delivery {
  delivered,     // 2xx
  dropped,       // a 4xx other than 401: the server will never take it (a bug); logged
  unauthorized,  // 401: the token is wrong; the caller exits 1
  abandoned,     // a stop was requested and the last quick tries failed too
};

// POSTs `fields` to /api/worker/jobs/{id}/{route} until one of the above. The backoff's
// ceiling starts at 0.5 s and doubles up to `max_backoff_s`; each wait is drawn from its upper
// half (equal jitter). Once a stop is requested, a couple more tries a
// moment apart (short timeouts), then `abandoned`.
Delivery deliver(ServerClient& client, const ClaimedJob& job, std::string_view route,
                 const nlohmann::json& fields, double max_backoff_s, const Log& log);

}  // namespace dilatancy::worker
