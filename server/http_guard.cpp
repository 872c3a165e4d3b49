#include "http_guard.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dilatancy::service {

namespace {

using Clock = std::chrono::steady_clock;

thread_local bool tls_from_reserve = false;
thread_local bool tls_head_too_large = false;

int to_ms(double seconds) { return static_cast<int>(std::max(0.0, seconds) * 1000 + 0.5); }

// poll() for `events`, restarted on EINTR; >0 ready, 0 timed out, <0 error.
int wait_for(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    return r;
  }
}

std::string address_text(const sockaddr_storage& a, int& port) {
  char text[INET6_ADDRSTRLEN] = "";
  port = 0;
  if (a.ss_family == AF_INET) {
    const auto& in = reinterpret_cast<const sockaddr_in&>(a);
    ::inet_ntop(AF_INET, &in.sin_addr, text, sizeof text);
    port = ntohs(in.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& in6 = reinterpret_cast<const sockaddr_in6&>(a);
    ::inet_ntop(AF_INET6, &in6.sin6_addr, text, sizeof text);
    port = ntohs(in6.sin6_port);
  }
  return text;
}

// A socket as httplib reads and writes it, with reads bounded by a per-request deadline
// besides the per-read timeout. httplib reads a request's head a byte at a time, hence the
// buffer.
class DeadlineStream final : public httplib::Stream {
 public:
  static constexpr std::size_t kMaxHeadBytes = 64 * 1024;  // request line and headers, in all

  DeadlineStream(int sock, const HttpLimits& limits) : sock_(sock), limits_(limits) {}

  void start_request() {
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(limits_.request_timeout_s));
    timed_out_ = false;
    head_too_large_ = tls_head_too_large = false;
    line_bytes_ = 0;
    written_ = 0;
  }
  bool timed_out() const { return timed_out_; }
  bool head_too_large() const { return head_too_large_; }
  std::size_t written() const { return written_; }

  bool is_readable() const override {
    if (off_ < len_) return true;
    const auto left = std::chrono::duration<double>(deadline_ - Clock::now()).count();
    if (left <= 0) {
      timed_out_ = true;
      return false;
    }
    const double wait = std::min(left, limits_.read_timeout_s);
    const int r = wait_for(sock_, POLLIN, to_ms(wait));
    if (r == 0 && wait == left) timed_out_ = true;
    return r > 0;
  }

  bool is_writable() const override {
    if (wait_for(sock_, POLLOUT, to_ms(limits_.write_timeout_s)) <= 0) return false;
    // Alive unless the peer closed: readable with nothing to read.
    if (wait_for(sock_, POLLIN, 0) <= 0) return true;
    char c;
    return ::recv(sock_, &c, 1, MSG_PEEK | MSG_DONTWAIT) > 0;
  }

  ssize_t read(char* ptr, std::size_t size) override {
    // httplib reads the request line and headers (and chunk-size lines) a byte at a time and
    // bodies in blocks; it caps each line at 8 KiB but not their number.
    if (size == 1 && ++line_bytes_ > kMaxHeadBytes) {
      head_too_large_ = tls_head_too_large = true;
      return -1;
    }
    if (off_ == len_) {
      if (!is_readable()) return -1;
      ssize_t n;
      do n = ::recv(sock_, buffer_, sizeof buffer_, 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      off_ = 0;
      len_ = static_cast<std::size_t>(n);
    }
    const std::size_t n = std::min(size, len_ - off_);
    std::memcpy(ptr, buffer_ + off_, n);
    off_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (wait_for(sock_, POLLOUT, to_ms(limits_.write_timeout_s)) <= 0) return -1;
    ssize_t n;
    do n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    if (n > 0) written_ += static_cast<std::size_t>(n);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) ip = address_text(a, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) ip = address_text(a, port);
  }
  socket_t socket() const override { return sock_; }

 private:
  int sock_;
  const HttpLimits& limits_;
  Clock::time_point deadline_{};
  mutable bool timed_out_ = false;
  bool head_too_large_ = false;
  std::size_t line_bytes_ = 0;
  std::size_t written_ = 0;
  char buffer_[4096];
  std::size_t off_ = 0, len_ = 0;
};

void write_all(int sock, const std::string& text, int timeout_ms) {
  std::size_t done = 0;
  while (done < text.size() && wait_for(sock, POLLOUT, timeout_ms) > 0) {
    const ssize_t n = ::send(sock, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

std::string plain_response(int status, const char* reason, const std::string& error, int retry_after_s) {
  const std::string body = "{\"error\":\"" + error + "\",\"field\":null}";
  std::string head = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n";
  if (retry_after_s > 0) head += "Retry-After: " + std::to_string(retry_after_s) + "\r\n";
  return head + "Content-Type: application/json\r\nConnection: close\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

// Closing with unread input makes the kernel send a reset, which can destroy the answer in
// flight: read what came, answer, half-close, drain briefly, close.
void answer_and_close(int sock, const std::string& response) {
  char sink[4096];
  if (wait_for(sock, POLLIN, 50) > 0) (void)::recv(sock, sink, sizeof sink, MSG_DONTWAIT);
  write_all(sock, response, 1000);
  ::shutdown(sock, SHUT_WR);
  const auto until = Clock::now() + std::chrono::milliseconds(200);
  while (Clock::now() < until && wait_for(sock, POLLIN, 50) > 0)
    if (::recv(sock, sink, sizeof sink, MSG_DONTWAIT) <= 0) break;
}

class ConnectionThreads final : public httplib::TaskQueue {
 public:
  explicit ConnectionThreads(std::size_t max_threads) : max_threads_(std::max<std::size_t>(1, max_threads)) {}
  ~ConnectionThreads() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::lock_guard lock(mutex_);
    tasks_.push_back(std::move(fn));
    if (tasks_.size() > idle_ && threads_.size() < max_threads_) threads_.emplace_back([this] { run(); });
    ready_.notify_one();
  }

  void shutdown() override {
    std::vector<std::thread> threads;
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
      threads.swap(threads_);
    }
    ready_.notify_all();
    for (auto& t : threads) t.join();
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      ++idle_;
      ready_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      --idle_;
      if (tasks_.empty()) return;  // stopping, nothing left to serve
      auto fn = std::move(tasks_.front());
      tasks_.pop_front();
      lock.unlock();
      fn();
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_;
  std::vector<std::thread> threads_;
  std::size_t idle_ = 0;
  std::size_t max_threads_;
  bool stopping_ = false;
};

}  // namespace

GuardedServer::GuardedServer(const HttpLimits& limits) : limits_(limits) {
  const HttpLimits l = limits_;
  new_task_queue = [l] {
    // Room for every connection we serve plus those we are refusing at the moment.
    return new_connection_threads(static_cast<std::size_t>(l.max_connections) + 64);
  };
  set_keep_alive_max_count(static_cast<std::size_t>(l.keep_alive_requests));
  set_tcp_nodelay(true);
}

void GuardedServer::widen_backlog(int backlog) {
  const socket_t s = svr_sock_;
  if (s != INVALID_SOCKET) ::listen(s, backlog);  // Linux updates the backlog of a listening socket
}

HttpCounters GuardedServer::counters() const {
  return HttpCounters{open_.load(), served_.load(), refused_.load(), timed_out_.load()};
}

bool serving_from_reserve() { return tls_from_reserve; }
bool request_head_too_large() { return tls_head_too_large; }

httplib::TaskQueue* new_connection_threads(std::size_t max_threads) { return new ConnectionThreads(max_threads); }

bool GuardedServer::process_and_close_socket(socket_t sock) {
  const long long open = open_.fetch_add(1) + 1;
  bool ok = false;
  if (open > limits_.max_connections) {
    ++refused_;
    refuse(sock);
  } else {
    ++served_;
    tls_from_reserve = open > limits_.max_connections - limits_.worker_reserve;
    ok = serve(sock);
    tls_from_reserve = false;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  open_.fetch_sub(1);
  return ok;
}

void GuardedServer::refuse(socket_t sock) {
  answer_and_close(sock, plain_response(503, "Service Unavailable",
                                        "the server has its " + std::to_string(limits_.max_connections) +
                                            " connections open (--max-connections); retry later",
                                        limits_.retry_after_s));
}

bool GuardedServer::serve(socket_t sock) {
  DeadlineStream stream(sock, limits_);
  bool ok = false;
  for (int left = limits_.keep_alive_requests; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    // Idle between requests: up to keep_alive_s, waking to notice a stopping server.
    bool readable = false;
    for (int waited = 0; !readable && waited < to_ms(limits_.keep_alive_s) && svr_sock_ != INVALID_SOCKET;
         waited += 100)
      readable = wait_for(sock, POLLIN, std::min(100, to_ms(limits_.keep_alive_s) - waited)) > 0;
    if (!readable) break;
    stream.start_request();
    bool closed = false;
    ok = process_request(stream, left == 1, closed, nullptr);
    if (!ok) {
      if (stream.head_too_large() && stream.written() == 0)
        write_all(sock,
                  plain_response(431, "Request Header Fields Too Large",
                                 kHeadTooLarge, 0),
                  1000);
      if (stream.timed_out()) {
        ++timed_out_;
        if (stream.written() == 0)
          write_all(sock,
                    plain_response(408, "Request Timeout",
                                   "the request was not received within " +
                                       std::to_string(to_ms(limits_.request_timeout_s) / 1000) +
                                       " s (--request-timeout-s)",
                                   0),
                    1000);
      }
      break;
    }
    if (closed) break;
  }
  return ok;
}

}  // namespace dilatancy::service
