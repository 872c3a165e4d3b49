#include "server_client.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include <httplib.h>

namespace dilatancy::worker {

namespace {

std::chrono::microseconds micros(double seconds) {
  return std::chrono::microseconds(std::llround(seconds * 1e6));
}

std::optional<double> positive_number(const nlohmann::json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v) || v <= 0) return std::nullopt;
  return v;
}

// Job ids are integers today; a string id is taken if it needs no escaping in a path.
std::optional<std::string> path_segment(const nlohmann::json& id) {
  if (id.is_number_integer()) return std::to_string(id.get<long long>());
  if (!id.is_string()) return std::nullopt;
  const std::string s = id.get<std::string>();
  if (s.empty()) return std::nullopt;
  for (char c : s) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    if (!safe) return std::nullopt;
  }
  return s;
}

std::string network_error(httplib::Error e) {
  switch (e) {
    case httplib::Error::Connection: return "could not connect";
    case httplib::Error::ConnectionTimeout: return "connect timed out";
    case httplib::Error::Read: return "no reply (read failed or timed out)";
    case httplib::Error::Write: return "could not send the request";
    default: return httplib::to_string(e);
  }
}

}  // namespace

std::string Reply::describe() const {
  if (status == 0) return "no answer: " + problem;
  std::string out = "HTTP " + std::to_string(status);
  if (!problem.empty()) out += ": " + problem;
  return out;
}

std::optional<ClaimedJob> parse_claim(const nlohmann::json& body, std::string& problem) {
  if (!body.is_object() || !body.contains("job") || !body["job"].is_object()) {
    problem = "no \"job\" object in the claim's answer";
    return std::nullopt;
  }
  const nlohmann::json& j = body["job"];
  ClaimedJob job;
  const auto id = j.contains("id") ? path_segment(j["id"]) : std::nullopt;
  if (!id) {
    problem = "job.id missing or not an integer";
    return std::nullopt;
  }
  job.id = *id;
  job.attempt = j.value("attempt", nlohmann::json());
  job.params = j.value("params", nlohmann::json::object());
  // Missing timings are a server bug, but not a reason to refuse work: heartbeats every third
  // of the lease (of 30 s when that is missing too) leave room for two lost ones.
  job.lease_s = positive_number(body, "lease_s").value_or(30);
  job.heartbeat_s = positive_number(body, "heartbeat_s").value_or(job.lease_s / 3);
  if (body.contains("checkpoint") && body["checkpoint"].is_object() && body["checkpoint"].contains("url") &&
      body["checkpoint"]["url"].is_string())
    job.checkpoint = body["checkpoint"];
  return job;
}

ServerClient::ServerClient(Connection connection, Timeouts timeouts)
    : connection_(std::move(connection)), http_(std::make_unique<httplib::Client>(connection_.server)) {
  http_->set_connection_timeout(micros(timeouts.connect_s));
  http_->set_read_timeout(micros(timeouts.read_s));
  http_->set_write_timeout(micros(timeouts.read_s));
  if (!connection_.token.empty()) http_->set_bearer_token_auth(connection_.token);
}

ServerClient::~ServerClient() = default;

Reply ServerClient::claim(const std::string& host, const std::string& engine_version,
                          std::optional<double> remaining_s, const std::string& slurm_job, bool checkpoints) {
  nlohmann::json body = {{"worker_id", connection_.worker_id}, {"host", host}, {"engine_version", engine_version}};
  if (remaining_s) body["remaining_s"] = *remaining_s;
  if (remaining_s && checkpoints) body["checkpoints"] = true;
  if (!slurm_job.empty()) body["slurm_job"] = slurm_job;
  return post("/api/worker/claim", body);
}

Reply ServerClient::post_job(const ClaimedJob& job, std::string_view route, nlohmann::json fields) {
  fields["worker_id"] = connection_.worker_id;
  fields["attempt"] = job.attempt;
  return post("/api/worker/jobs/" + job.id + "/" + std::string(route), fields);
}

Reply ServerClient::get_bytes(const std::string& path, std::string& bytes) {
  Reply reply;
  const httplib::Result res = http_->Get(path);
  if (!res) {
    reply.problem = network_error(res.error());
    return reply;
  }
  reply.status = res->status;
  if (reply.ok()) {
    bytes = res->body;
    return reply;
  }
  reply.body = nlohmann::json::parse(res->body, nullptr, false);
  if (reply.body.is_discarded()) reply.body = nullptr;
  reply.problem = reply.body.is_object() && reply.body.contains("error") && reply.body["error"].is_string()
                      ? reply.body["error"].get<std::string>()
                      : res->body.substr(0, 200);
  return reply;
}

Reply ServerClient::post(const std::string& path, const nlohmann::json& body) {
  Reply reply;
  // Non-finite numbers never reach here (the engine writes them as null); `replace` keeps a
  // stray invalid UTF-8 byte in an error message from throwing.
  const std::string text = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const httplib::Result res = http_->Post(path, text, "application/json");
  if (!res) {
    reply.problem = network_error(res.error());
    return reply;
  }
  reply.status = res->status;
  reply.body = nlohmann::json::parse(res->body, nullptr, false);
  if (reply.body.is_discarded()) reply.body = nullptr;
  if (reply.body.is_object() && reply.body.contains("error") && reply.body["error"].is_string()) {
    reply.problem = reply.body["error"].get<std::string>();
  } else if (!reply.ok()) {
    reply.problem = res->body.substr(0, 200);
  }
  return reply;
}

}  // namespace dilatancy::worker
