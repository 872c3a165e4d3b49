// The service under load and hostile clients (issue 15): hundreds of event streams and
// slowloris connections must not stop the queue; the caps answer 503 with Retry-After; a
// reader that comes back with Last-Event-ID misses nothing; a private server wants its token
// for reads. Real server and workers on loopback; the crowds are raw sockets
// (server/bench/load_clients.hpp). Latency figures are the load bench's (docs/performance-log.md); here the
// bounds are the ones a stopped queue would break (20 s timeouts, in the issue).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <optional>
#include <thread>

#include "harness.hpp"
#include "load_clients.hpp"

namespace svc {
namespace {

using dilatancy::load::percentile;
using dilatancy::load::SlowCrowd;
using dilatancy::load::StreamCrowd;

// Everything one GET `target` (an event stream) sends (the head included) until `enough`
// says what came so far is what the test waits for, and then for `then_ms` more: the window
// in which what must not follow it would show. Bounded by `max_ms` (a stream that never sends
// what is waited for fails the test's checks then, whatever the machine's speed).
std::string read_events(int port, const std::string& target, const std::string& extra_headers,
                        const std::function<bool(const std::string&)>& enough, int then_ms = 300,
                        int max_ms = 30000) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "";
  }
  const std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers + "\r\n";
  (void)::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  std::string in;
  char buf[4096];
  auto until = Clock::now() + std::chrono::milliseconds(max_ms);
  bool waited_for = false;
  while (Clock::now() < until) {
    if (!waited_for && enough(in)) {
      waited_for = true;
      until = std::min(until, Clock::now() + std::chrono::milliseconds(then_ms));
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    in.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return in;
}

std::string read_events(int port, const std::string& extra_headers,
                        const std::function<bool(const std::string&)>& enough, int then_ms = 300) {
  return read_events(port, "/api/events", extra_headers, enough, then_ms);
}

bool has_resync(const std::string& text) { return text.find("event: resync") != std::string::npos; }

// The ids of the "event: job|sweep" messages in an SSE text, in order.
std::vector<std::string> event_ids(const std::string& text) {
  std::vector<std::string> ids;
  std::size_t at = 0;
  while ((at = text.find("id: ", at)) != std::string::npos) {
    const std::string id = text.substr(at + 4, text.find('\n', at) - at - 4);
    const auto ev = text.find("event: ", at);
    const std::string name = ev == std::string::npos ? "" : text.substr(ev + 7, text.find('\n', ev) - ev - 7);
    if (name == "job" || name == "sweep") ids.push_back(id);
    at += 4;
  }
  return ids;
}

class LoadTest : public ServiceTest {};

TEST_F(LoadTest, FiveHundredStreamsAndTwoHundredSlowClientsDoNotStopTheQueue) {
  Server& server = start_server({.workers = 0, .extra = {"--request-timeout-s", "3", "--max-streams", "600"}});
  StreamCrowd streams(server.port(), 500);
  SlowCrowd slow(server.port(), 200);
  ASSERT_TRUE(wait_until([&] { return streams.counts().connecting == 0; }, 20s)) << "the streams did not open";
  EXPECT_EQ(streams.counts().streaming, 500);

  start_worker(server, "w1");
  start_worker(server, "w2");
  Json spec = {{"name", "under load"}, {"preset", "draft"}, {"gamma", {{"log", {1e-3, 1e-1, 6}}}},
               {"mu", {0.5}},           {"params", tiny_params()}};
  const Json created = submit(server.api(), spec);
  const long long id = created["id"].get<long long>();

  // A reader beside the workers: health, results and the sweep, every 100 ms, each on a fresh
  // connection (as a script's curl), until the sweep is done.
  std::vector<double> ms;
  int answered = 0, asked = 0;
  std::string state;
  const auto t0 = Clock::now();
  // At least 5 s: past the 3 s request deadline of the slow clients.
  while ((state != "done" || seconds_since(t0) < 5) && seconds_since(t0) < 240) {
    for (const std::string& path : {std::string("/api/health"), "/api/results?sweep=" + std::to_string(id),
                                   "/api/sweeps/" + std::to_string(id)}) {
      Api fresh(server.port());
      const auto t = Clock::now();
      const Reply r = fresh.get(path);
      ms.push_back(1e3 * seconds_since(t));
      ++asked;
      if (r.status == 200) ++answered;
      if (r.status == 200 && path.rfind("/api/sweeps/", 0) == 0) state = r.json.value("state", "");
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(state, "done") << "the sweep did not finish under load: " << sweep(server.api(), id).dump();
  const Json summary = sweep(server.api(), id);
  EXPECT_EQ(summary["counts"]["done"], 6);
  EXPECT_EQ(summary["counts"]["failed"], 0);
  EXPECT_EQ(answered, asked);
  std::printf("reader under load: %d requests, p50 %.1f ms, p99 %.1f ms, max %.1f ms\n", asked, percentile(ms, 50),
              percentile(ms, 99), percentile(ms, 100));
  EXPECT_LT(percentile(ms, 100), 2000) << "a request waited behind the crowd";

  // Every stream saw the sweep end (events reach all 500, batched or not).
  ASSERT_TRUE(wait_until([&] { return streams.min_events("sweep") >= 1; }, 10s))
      << "a stream missed the sweep's events";
  const auto sc = streams.counts();
  EXPECT_EQ(sc.streaming, 500);
  // The slow clients were cut off at the request deadline (3 s), with a 408, and replaced.
  const auto lc = slow.counts();
  EXPECT_GT(lc.cut_off, 0);
  EXPECT_EQ(lc.answered_408, lc.cut_off);
  EXPECT_LT(lc.longest_s, 3 + 2.0);
  const Json health = server.api().get_ok("/api/health");
  EXPECT_GE(health["http"]["connections"]["timed_out"].get<long long>(), lc.cut_off);
  EXPECT_EQ(health["http"]["streams"]["open"], 500);
}

TEST_F(LoadTest, StreamsBeyondTheCapGet503WithRetryAfter) {
  Server& server = start_server({.workers = 0, .extra = {"--max-streams", "20"}});
  StreamCrowd streams(server.port(), 25);
  ASSERT_TRUE(wait_until([&] { return streams.counts().connecting == 0; }, 10s));
  const auto c = streams.counts();
  EXPECT_EQ(c.streaming, 20);
  EXPECT_EQ(c.refused, 5);
  EXPECT_EQ(c.statuses.at(503), 5);
  for (const auto& ra : c.retry_after) EXPECT_EQ(ra, "2");
  // The queue itself is untouched by the cap.
  EXPECT_EQ(server.api().get("/api/health").status, 200);
}

TEST_F(LoadTest, ConnectionsBeyondTheCapAreRefusedAndTheLastOnesServeWorkersOnly) {
  // 64 connections, the last 16 for the worker routes.
  Server& server = start_server({.workers = 0, .extra = {"--max-connections", "64", "--max-streams", "40"}});
  const std::string version = server.api().get_ok("/api/health")["engine"].at("version");
  const Json claim_body = {{"worker_id", "w"}, {"host", "h"}, {"engine_version", version}};
  std::optional<SlowCrowd> slow;
  slow.emplace(server.port(), 48, 1s);  // a byte a second: inside the read timeout and the request deadline
  // Each Api request is a connection of its own: the 49th is in the reserve.
  Reply health;
  ASSERT_TRUE(wait_until([&] {
    health = server.api().get("/api/health");
    return health.status == 503;
  }, 10s)) << "the 49th connection was not in the reserve: " << health.describe();
  EXPECT_EQ(health.header("Retry-After"), "2");
  EXPECT_NE(health.json.value("error", "").find("kept for workers"), std::string::npos) << health.describe();
  // There a claim is still served, and nothing else.
  const Reply claim = server.api().post("/api/worker/claim", claim_body);
  EXPECT_EQ(claim.status, 204) << claim.describe();
  EXPECT_EQ(server.api().get("/api/sweeps").status, 503);
  // Past 64, refused at the door, also for workers.
  std::optional<SlowCrowd> more;
  more.emplace(server.port(), 16, 1s);
  Reply refused;
  ASSERT_TRUE(wait_until([&] {
    refused = server.api().post("/api/worker/claim", claim_body);
    return refused.status == 503;
  }, 10s)) << "a connection past --max-connections was served: " << refused.describe();
  EXPECT_NE(refused.json.value("error", "").find("--max-connections"), std::string::npos) << refused.describe();
  EXPECT_EQ(refused.header("Retry-After"), "2");
  // When the crowd leaves, everything is served again.
  more.reset();
  slow.reset();
  EXPECT_TRUE(wait_until([&] { return server.api().get("/api/sweeps").status == 200; }, 10s));
}

TEST_F(LoadTest, ReconnectingWithLastEventIdReplaysTheMissedEventsAndAStaleIdAsksForResync) {
  Server& server = start_server({.workers = 0, .extra = {"--event-ring", "16"}});
  // A reader watching while a fake worker moves one job through its states.
  const std::string version = server.api().get_ok("/api/health")["engine"].at("version");
  // The watcher says when it is subscribed (its hello came: the stream's cursor is set before
  // it) and reads until the last change below went by: the third heartbeat's job event
  // (fraction 0.75) and the sweep event published after it.
  std::string watched;
  std::atomic<bool> subscribed{false};
  std::thread watcher([&] {
    watched = read_events(server.port(), "", [&](const std::string& text) {
      if (text.find(": dilatancy events") != std::string::npos) subscribed = true;
      const std::size_t last = text.find("\"fraction\":0.75");
      return last != std::string::npos && text.find("event: sweep", last) != std::string::npos;
    });
  });
  struct Join {
    std::thread& t;
    ~Join() { if (t.joinable()) t.join(); }
  } join{watcher};
  ASSERT_TRUE(wait_until([&] { return subscribed.load(); }, 60s)) << "the watcher's stream did not open";
  Json spec = {{"name", "replay"}, {"preset", "draft"}, {"gamma", {0.01}}, {"mu", {0.5}}, {"params", tiny_params()}};
  submit(server.api(), spec);
  const Json claim =
      server.api().post_ok("/api/worker/claim", {{"worker_id", "w"}, {"host", "h"}, {"engine_version", version}});
  const std::string base = "/api/worker/jobs/" + claim["job"]["id"].dump();
  for (int k = 1; k <= 3; ++k)
    server.api().post_ok(base + "/heartbeat",
                         {{"worker_id", "w"}, {"attempt", claim["job"]["attempt"]}, {"progress", {{"fraction", k / 4.0}}}});
  watcher.join();
  const auto ids = event_ids(watched);
  ASSERT_GE(ids.size(), 4u) << watched;

  // Back after the second event: everything after it, in order, and nothing before. Read
  // until that many came (or a resync, which fails the check), then a while longer for more.
  const auto replayed = [&](const std::string& text) { return event_ids(text).size() >= ids.size() - 2 || has_resync(text); };
  const std::string again = read_events(server.port(), "Last-Event-ID: " + ids[1] + "\r\n", replayed);
  const auto replay = event_ids(again);
  ASSERT_EQ(replay.size(), ids.size() - 2) << again;
  EXPECT_TRUE(std::equal(replay.begin(), replay.end(), ids.begin() + 2));
  // The same through the query, for clients that cannot set headers.
  const std::string q = read_events(server.port(), "/api/events?last_event_id=" + ids[1], "", replayed);
  EXPECT_EQ(event_ids(q), replay);

  // Twenty more events push the first ones out of the ring (16): that id gets a resync, and
  // no replay follows it. The sweep's events are throttled (issue 33), so its last one may be
  // published after the reconnect: a live event, newer than any the ring held before, which
  // is allowed; a replay would be of older ones. The last heartbeat (0.95) marks "before".
  std::atomic<bool> watching{false};
  std::string before;
  std::thread settled([&] {
    before = read_events(server.port(), "", [&](const std::string& text) {
      if (text.find(": dilatancy events") != std::string::npos) watching = true;
      return text.find("\"fraction\":0.95") != std::string::npos;
    }, 0);
  });
  struct Join settled_join{settled};
  ASSERT_TRUE(wait_until([&] { return watching.load(); }, 60s)) << "the second watcher's stream did not open";
  for (int k = 0; k < 20; ++k)
    server.api().post_ok(base + "/heartbeat", {{"worker_id", "w"},
                                               {"attempt", claim["job"]["attempt"]},
                                               {"progress", {{"fraction", k == 19 ? 0.95 : 0.9}}}});
  settled.join();
  const auto seq = [](const std::string& id) { return std::stoull(id.substr(id.rfind('-') + 1)); };
  const auto seen = event_ids(before);
  ASSERT_FALSE(seen.empty()) << before;
  const std::string stale = read_events(server.port(), "Last-Event-ID: " + ids[0] + "\r\n", has_resync, 500);
  EXPECT_TRUE(has_resync(stale)) << stale;
  for (const std::string& id : event_ids(stale))
    EXPECT_GT(seq(id), seq(seen.back())) << "a resync is followed by a partial replay: " << stale;
  // An id from another server run (a restart) too.
  const std::string other_run = read_events(server.port(), "Last-Event-ID: 12ab-3\r\n", has_resync);
  EXPECT_TRUE(has_resync(other_run)) << other_run;
}

TEST_F(LoadTest, ARequestHeadOver64KiBIsRefusedWith431) {
  Server& server = start_server({.workers = 0});
  httplib::Headers many;
  for (int k = 0; k < 100; ++k) many.emplace("X-Filler-" + std::to_string(k), std::string(1000, 'a'));  // each line legal
  httplib::Client c("127.0.0.1", server.port());
  auto r = c.Get("/api/health", many);
  ASSERT_TRUE(r) << "no answer";
  EXPECT_EQ(r->status, 431) << r->body;
  many.erase(many.begin(), std::next(many.begin(), 50));  // 50 KiB: served
  r = c.Get("/api/health", many);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST_F(LoadTest, APrivateServerWantsItsTokenForReadsAndComparesItWhole) {
  Server& server = start_server({.workers = 0, .token = "s3cret-token", .extra = {"--private"}});
  Api anonymous(server.port());
  for (const char* path : {"/api/sweeps", "/api/results", "/api/health", "/api/events"}) {
    const Reply r = anonymous.get(path);
    EXPECT_EQ(r.status, 401) << path << ": " << r.describe();
    EXPECT_EQ(r.json.value("field", ""), "Authorization") << path;
  }
  for (const char* wrong : {"s3cret-tokeX", "s3cret-token-and-more", "s3cret", ""}) {
    Api guess(server.port(), wrong);
    EXPECT_EQ(guess.get("/api/sweeps").status, 401) << "token \"" << wrong << "\"";
  }
  EXPECT_EQ(server.api().get("/api/sweeps").status, 200);
  // The page itself is code, not data: served without the token.
  EXPECT_EQ(anonymous.get("/").status, 200);

  // --private without a token is refused at the start.
  Child& bad = spawn_server_raw({"--db", dir_ / "other.sqlite", "--port", "0", "--workers", "0", "--private"}, "no-token");
  const auto status = bad.wait(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(describe_status(*status), "exited 2");
  EXPECT_NE(bad.log().find("--private needs a token"), std::string::npos) << bad.log();
}

}  // namespace
}  // namespace svc
