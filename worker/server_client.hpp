#pragma once
// The worker's side of the HTTP protocol (server/API.md, "Worker routes"): one POST per call,
// the token on every request, the answer decoded. What an answer means (retry, give up, exit)
// is decided by the callers. One ServerClient per thread: httplib's client is not meant to be
// shared by concurrent requests.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace httplib {
class Client;
}

namespace dilatancy::worker {

struct Connection {
  std::string server;     // "http://HOST:PORT"
  std::string token;      // empty: no Authorization header
  std::string worker_id;  // sent in every body
};

struct Timeouts {
  double connect_s = 5;
  double read_s = 30;  // also the write timeout: a result is a few hundred kB at most
};

struct Reply {
  int status = 0;       // the HTTP status; 0 when no answer came (refused, timed out, reset)
  nlohmann::json body;  // the parsed body; null when empty or not JSON
  std::string problem;  // status 0: the network error; otherwise the server's "error" text

  // Worth retrying: the server was unreachable or failed (5xx).
  bool transient() const { return status == 0 || status >= 500; }
  bool ok() const { return status >= 200 && status < 300; }
  std::string describe() const;  // "HTTP 404: no such job" or "no answer: Connection refused"
};

// A job the server handed out. `attempt` is echoed back as received.
struct ClaimedJob {
  std::string id;  // the path segment in /api/worker/jobs/{id}/...
  nlohmann::json attempt;
  nlohmann::json params;
  double lease_s = 0;
  double heartbeat_s = 0;
  // The job's latest checkpoint, when the server has one (API.md "Checkpoints"): {"url",
  // "bytes", "step", "phase", "fraction", "position", ...}; null otherwise.
  nlohmann::json checkpoint;
};

// The job in a 200 claim answer, or nothing (with `problem` set) when the answer lacks one.
std::optional<ClaimedJob> parse_claim(const nlohmann::json& body, std::string& problem);

class ServerClient {
 public:
  explicit ServerClient(Connection connection, Timeouts timeouts = {});
  ~ServerClient();
  ServerClient(const ServerClient&) = delete;
  ServerClient& operator=(const ServerClient&) = delete;

  const Connection& connection() const { return connection_; }

  // POST /api/worker/claim {worker_id, host, engine_version[, remaining_s][, slurm_job]}.
  // checkpoints: this worker hands on what it cannot finish (sent with remaining_s only).
  Reply claim(const std::string& host, const std::string& engine_version,
              std::optional<double> remaining_s = std::nullopt, const std::string& slurm_job = "",
              bool checkpoints = false);

  // GET path; the body's bytes in `bytes` when the answer is 200.
  Reply get_bytes(const std::string& path, std::string& bytes);

  // POST /api/worker/jobs/{id}/{route} with `fields` plus worker_id and attempt.
  // route: "heartbeat", "result", "failure", "release".
  Reply post_job(const ClaimedJob& job, std::string_view route, nlohmann::json fields);

 private:
  Reply post(const std::string& path, const nlohmann::json& body);

  Connection connection_;
  std::unique_ptr<httplib::Client> http_;
};

}  // namespace dilatancy::worker
