#include "load_clients.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace dilatancy::load {

namespace {

using Clock = std::chrono::steady_clock;

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("connect: " + std::string(std::strerror(e)));
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

void send_text(int fd, const std::string& text) {
  std::size_t done = 0;
  for (int tries = 0; done < text.size() && tries < 100; ++tries) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n > 0) done += static_cast<std::size_t>(n);
    else if (n < 0 && errno != EAGAIN && errno != EINTR) return;
    else {
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 10);
    }
  }
}

}  // namespace

bool ensure_descriptors(long n) {
  rlimit lim{};
  if (getrlimit(RLIMIT_NOFILE, &lim) != 0) return false;
  if (static_cast<long>(lim.rlim_cur) >= n) return true;
  lim.rlim_cur = std::min<rlim_t>(static_cast<rlim_t>(n), lim.rlim_max);
  return setrlimit(RLIMIT_NOFILE, &lim) == 0 && static_cast<long>(lim.rlim_cur) >= n;
}

double percentile(std::vector<double> ms, double p) {
  if (ms.empty()) return 0;
  std::sort(ms.begin(), ms.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(ms.size())));
  return ms[std::min(ms.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// ---- StreamCrowd ------------------------------------------------------------------------------

StreamCrowd::StreamCrowd(int port, int count, const std::string& path) : port_(port), path_(path) {
  if (!ensure_descriptors(count + 512L)) throw std::runtime_error("cannot open enough descriptors (ulimit -n)");
  conns_.resize(static_cast<std::size_t>(count));
  const std::string request =
      "GET " + path_ + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\nCache-Control: no-cache\r\n\r\n";
  for (auto& c : conns_) {
    c.fd = connect_loopback(port_);
    send_text(c.fd, request);
  }
  thread_ = std::thread([this] { run(); });
}

StreamCrowd::~StreamCrowd() {
  stop_ = true;
  thread_.join();
  for (auto& c : conns_)
    if (c.fd >= 0) ::close(c.fd);
}

void StreamCrowd::run() {
  std::vector<pollfd> fds(conns_.size());
  char buf[8192];
  while (!stop_) {
    for (std::size_t i = 0; i < conns_.size(); ++i) fds[i] = {conns_[i].closed ? -1 : conns_[i].fd, POLLIN, 0};
    if (::poll(fds.data(), fds.size(), 100) <= 0) continue;
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < conns_.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Conn& c = conns_[i];
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        c.closed = true;
        continue;
      }
      if (n < 0) continue;
      c.in.append(buf, static_cast<std::size_t>(n));
      if (!c.head_done) {
        const auto end = c.in.find("\r\n\r\n");
        if (end == std::string::npos) continue;
        c.head_done = true;
        if (c.in.rfind("HTTP/1.1 ", 0) == 0) c.status = std::atoi(c.in.c_str() + 9);
        const auto ra = c.in.find("Retry-After: ");
        if (ra != std::string::npos && ra < end) c.retry_after = c.in.substr(ra + 13, c.in.find("\r\n", ra) - ra - 13);
        c.in.erase(0, end + 4);
      }
      // Whole lines only: an event's lines may arrive in two reads.
      std::size_t start = 0, nl;
      while ((nl = c.in.find('\n', start)) != std::string::npos) {
        if (c.in.compare(start, 7, "event: ") == 0) {
          std::string name = c.in.substr(start + 7, nl - start - 7);
          if (!name.empty() && name.back() == '\r') name.pop_back();
          ++c.events[name];
        }
        start = nl + 1;
      }
      c.in.erase(0, start);
    }
  }
}

StreamCrowd::Counts StreamCrowd::counts() const {
  std::lock_guard lock(mutex_);
  Counts out;
  for (const auto& c : conns_) {
    if (c.status == 0 && !c.closed) ++out.connecting;
    else if (c.status == 200 && !c.closed) ++out.streaming;
    else if (c.status == 200) ++out.closed;
    else ++out.refused;
    if (c.status != 0) ++out.statuses[c.status];
    if (c.status != 200 && c.status != 0) out.retry_after.push_back(c.retry_after);
    for (const auto& [name, n] : c.events) out.events += n;
  }
  return out;
}

long long StreamCrowd::min_events(const std::string& name) const {
  std::lock_guard lock(mutex_);
  long long lowest = -1;
  for (const auto& c : conns_) {
    if (c.status != 200 || c.closed) continue;
    const auto it = c.events.find(name);
    const long long n = it == c.events.end() ? 0 : it->second;
    lowest = lowest < 0 ? n : std::min(lowest, n);
  }
  return std::max(0LL, lowest);
}

// ---- SlowCrowd --------------------------------------------------------------------------------

namespace {
// A request head that never ends: after the request line, one header whose value grows.
const std::string kSlowHead = "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + std::string(8000, 'a');
}  // namespace

SlowCrowd::SlowCrowd(int port, int count, std::chrono::milliseconds byte_every) : port_(port), byte_every_(byte_every) {
  if (!ensure_descriptors(count + 512L)) throw std::runtime_error("cannot open enough descriptors (ulimit -n)");
  conns_.resize(static_cast<std::size_t>(count));
  for (auto& c : conns_) {
    c.fd = connect_loopback(port_);
    c.opened = Clock::now();
  }
  thread_ = std::thread([this] { run(); });
}

SlowCrowd::~SlowCrowd() {
  stop_ = true;
  thread_.join();
  for (auto& c : conns_)
    if (c.fd >= 0) ::close(c.fd);
}

void SlowCrowd::run() {
  std::vector<pollfd> fds(conns_.size());
  char buf[4096];
  auto next_byte = Clock::now();
  while (!stop_) {
    if (Clock::now() >= next_byte) {
      std::lock_guard lock(mutex_);
      for (auto& c : conns_) {
        if (c.closed || c.sent >= kSlowHead.size()) continue;
        if (::send(c.fd, kSlowHead.data() + c.sent, 1, MSG_NOSIGNAL) == 1) ++c.sent;
      }
      next_byte += byte_every_;
    }
    for (std::size_t i = 0; i < conns_.size(); ++i) fds[i] = {conns_[i].closed ? -1 : conns_[i].fd, POLLIN, 0};
    if (::poll(fds.data(), fds.size(), 50) <= 0) continue;
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < conns_.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Conn& c = conns_[i];
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n > 0) {
        c.in.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      // Cut off: noted, and a new one opened in its place, as an attacker would.
      ++cut_off_;
      if (c.in.rfind("HTTP/1.1 408", 0) == 0) ++answered_408_;
      longest_s_ = std::max(longest_s_, std::chrono::duration<double>(Clock::now() - c.opened).count());
      ::close(c.fd);
      c = Conn{};
      try {
        c.fd = connect_loopback(port_);
        c.opened = Clock::now();
      } catch (const std::exception&) {
        c.closed = true;
      }
    }
  }
}

SlowCrowd::Counts SlowCrowd::counts() const {
  std::lock_guard lock(mutex_);
  Counts out;
  for (const auto& c : conns_) out.open += c.closed ? 0 : 1;
  out.cut_off = cut_off_;
  out.answered_408 = answered_408_;
  out.longest_s = longest_s_;
  return out;
}

}  // namespace dilatancy::load
