#pragma once
// The HTTP server's connection handling, in place of cpp-httplib's: a thread per open
// connection (so an event stream or a slow client never holds up a worker's claim), a stated
// cap on connections, a deadline on reading each request (so a client sending one byte a
// second is cut off), and a reserve of connections that serves the worker routes only.
//
// cpp-httplib 0.11 serves each connection from a fixed thread pool and queues the rest:
// 64 open event streams were enough to stop every claim and heartbeat (issue 15). Its reads
// time out per read, not per request, so a slow sender keeps its thread for as long as it
// likes. process_and_close_socket is the library's virtual hook for one connection
// (SSLServer overrides it too); process_request, which parses and routes one request, is
// protected. The keep-alive loop around it is ours.
#include <atomic>
#include <cstddef>
#include <string>

#include <httplib.h>

namespace dilatancy::service {

struct HttpLimits {
  int max_connections = 2048;    // open connections; beyond: 503 + Retry-After, closed
  int worker_reserve = 64;       // the last this many of them serve /api/worker/* only
  double request_timeout_s = 60; // reading one request, its head and its body
  double read_timeout_s = 5;     // one read, within a request
  double write_timeout_s = 5;    // one write (a reader that stops reading is dropped)
  double keep_alive_s = 2;       // an idle connection between requests
  int keep_alive_requests = 100; // requests on one connection before it is closed
  int retry_after_s = 2;         // the Retry-After of a refused connection
};

struct HttpCounters {
  long long open = 0;       // connections being served now
  long long served = 0;     // connections accepted since the start
  long long refused = 0;    // over max_connections
  long long timed_out = 0;  // requests cut off at request_timeout_s
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(const HttpLimits& limits);

  // After bind_to_port: the kernel's accept queue (httplib asks for 5) made long enough for
  // a burst of connections without dropped SYNs (a dropped SYN costs the client 1 s).
  void widen_backlog(int backlog = 4096);

  HttpCounters counters() const;
  const HttpLimits& limits() const { return limits_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool serve(socket_t sock);
  void refuse(socket_t sock);

  HttpLimits limits_;
  std::atomic<long long> open_{0}, served_{0}, refused_{0}, timed_out_{0};
};

// True in a handler serving a connection from the worker reserve (see HttpLimits): the
// routes answer anything but the worker routes there with 503.
bool serving_from_reserve();

// True in the error handler when the request's line and headers ran over 64 KiB in all
// (httplib caps each line, not their number): the answer is 431.
bool request_head_too_large();
inline constexpr const char* kHeadTooLarge = "the request line and headers are over 64 KiB in all";

// A task queue that runs each connection on its own thread: idle threads are reused, new
// ones started when none is idle, up to `max_threads` (then connections wait for a thread).
// Threads stay until shutdown, which joins them.
httplib::TaskQueue* new_connection_threads(std::size_t max_threads);

}  // namespace dilatancy::service
