#include "harness.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace svc {

#ifndef DILATANCY_SERVER_BIN
#error "DILATANCY_SERVER_BIN must name the dilatancy-server binary"
#endif
#ifndef DILATANCY_WORKER_BIN
#error "DILATANCY_WORKER_BIN must name the dilatancy-worker binary"
#endif

const char* server_bin() { return DILATANCY_SERVER_BIN; }
const char* worker_bin() { return DILATANCY_WORKER_BIN; }

// ---- time ---------------------------------------------------------------------------------

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                std::chrono::milliseconds every) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (pred()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(every);
  }
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- files --------------------------------------------------------------------------------

TempDir::TempDir() {
  char tmpl[] = "/tmp/dilatancy-service-test-XXXXXX";
  if (!mkdtemp(tmpl)) throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
  path_ = tmpl;
}

TempDir::~TempDir() {
  if (std::getenv("DILATANCY_KEEP_TEST_DIRS")) {
    std::fprintf(stderr, "[harness] kept %s\n", path_.c_str());
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string tail(const std::string& text, std::size_t lines) {
  std::size_t pos = text.size();
  if (pos > 0 && text[pos - 1] == '\n') --pos;
  for (std::size_t k = 0; k < lines && pos > 0; ++k) {
    const std::size_t nl = text.rfind('\n', pos - 1);
    if (nl == std::string::npos) return text;
    pos = nl;
  }
  return text.substr(pos == 0 ? 0 : pos + 1);
}

void create_file(const std::string& path) {
  std::ofstream out(path, std::ios::app);
  if (!out) throw std::runtime_error("cannot create " + path);
}

// ---- processes ----------------------------------------------------------------------------

Child::Child(std::string name, const std::vector<std::string>& argv, std::string log_path,
             const std::vector<std::string>& extra_env)
    : name_(std::move(name)), log_path_(std::move(log_path)) {
  if (argv.empty()) throw std::invalid_argument("Child: empty argv");
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> env;
  const auto replaced = [&](const char* e) {
    for (const auto& x : extra_env) {
      const std::size_t eq = x.find('=');
      if (eq != std::string::npos && std::strncmp(e, x.c_str(), eq + 1) == 0) return true;
    }
    return false;
  };
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "DILATANCY_TOKEN=", 16) != 0 && !replaced(*e)) env.push_back(*e);
  for (const auto& x : extra_env) env.push_back(const_cast<char*>(x.c_str()));
  env.push_back(nullptr);
  const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot open " + log_path_ + ": " + std::strerror(errno));
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();

  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(err));
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    ::signal(SIGPIPE, SIG_DFL);  // the test ignores it; the programs should see the default
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (null_fd >= 0) dup2(null_fd, 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    // Sockets the test's HTTP clients hold are not close-on-exec: keep them out of the child.
    close_range(3, ~0U, 0);
    execve(args[0], args.data(), env.data());
    const char msg[] = "harness: execve failed\n";
    (void)!write(2, msg, sizeof msg - 1);
    _exit(127);
  }
  pid_ = pid;
  ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
}

Child::~Child() { kill_and_reap(); }

bool Child::try_reap() {
  if (reaped_) return true;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    reaped_ = true;
    status_ = st;
  } else if (r < 0 && errno == ECHILD) {  // reaped elsewhere (pid_gone); status unknown
    reaped_ = true;
    status_ = -1;
  }
  return reaped_;
}

bool Child::running() { return !try_reap(); }

void Child::signal(int sig) {
  if (!try_reap()) ::kill(pid_, sig);
}

std::optional<int> Child::wait(std::chrono::milliseconds timeout) {
  wait_until([&] { return try_reap(); }, timeout, 10ms);
  return status();
}

void Child::kill_and_reap() {
  if (pid_ <= 0 || try_reap()) return;
  ::kill(pid_, SIGKILL);
  wait(10s);
}

std::string describe_status(int status) {
  if (status == -1) return "exited (status unknown)";
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

std::optional<ProcStat> proc_stat(pid_t pid) {
  const std::string text = read_file("/proc/" + std::to_string(pid) + "/stat");
  // "pid (comm) S ppid ...": comm may hold spaces and parentheses, so read after the last ')'.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos || close + 2 >= text.size()) return std::nullopt;
  std::istringstream rest(text.substr(close + 2));
  ProcStat s{};
  if (!(rest >> s.state >> s.ppid)) return std::nullopt;
  return s;
}

std::string proc_cmdline(pid_t pid) {
  std::string text = read_file("/proc/" + std::to_string(pid) + "/cmdline");
  for (char& c : text)
    if (c == '\0') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

bool pid_gone(pid_t pid) {
  const auto s = proc_stat(pid);
  if (!s) return true;
  if (s->state == 'Z' || s->state == 'X') {
    if (s->ppid == getpid()) waitpid(pid, nullptr, WNOHANG);  // an orphan we adopted
    return true;
  }
  return false;
}

std::vector<pid_t> children_of(pid_t parent, const std::string& needle) {
  std::vector<pid_t> out;
  DIR* d = opendir("/proc");
  if (!d) return out;
  while (const dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (pid <= 0 || *end != '\0') continue;
    const auto s = proc_stat(static_cast<pid_t>(pid));
    if (!s || s->ppid != parent || s->state == 'Z' || s->state == 'X') continue;
    if (!needle.empty() && proc_cmdline(static_cast<pid_t>(pid)).find(needle) == std::string::npos)
      continue;
    out.push_back(static_cast<pid_t>(pid));
  }
  closedir(d);
  return out;
}

namespace {

// Whether 127.0.0.1:port can be bound now, without SO_REUSEADDR (so a port that something
// listens on, is connected from, or lingers in TIME_WAIT on counts as taken). With port 0 the
// kernel picks one; *bound gets the port that was bound.
bool can_bind(int port, int* bound = nullptr) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  if (ok && bound) {
    socklen_t len = sizeof a;
    ok = ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    *bound = ntohs(a.sin_port);
  }
  ::close(fd);
  return ok;
}

}  // namespace

int free_port() {
  int low = 32768, high = 60999;  // Linux's default ephemeral range
  {
    std::istringstream range(read_file("/proc/sys/net/ipv4/ip_local_port_range"));
    range >> low >> high;
  }
  constexpr int kFirst = 15000;
  if (low - kFirst >= 1000) {
    std::mt19937 rng(std::random_device{}() ^ static_cast<unsigned>(getpid()));
    std::uniform_int_distribution<int> pick(kFirst, low - 1);
    for (int k = 0; k < 100; ++k)
      if (const int p = pick(rng); can_bind(p)) return p;
  }
  int p = 0;
  if (can_bind(0, &p) && p > 0) return p;
  throw std::runtime_error(std::string("free_port: no free port on 127.0.0.1: ") + std::strerror(errno));
}

// ---- the test hooks -----------------------------------------------------------------------

std::vector<std::string> hold_env(double fraction, const std::string& release_file) {
  std::ostringstream at;
  at << "DILATANCY_TEST_HOLD_AT=" << fraction;
  std::vector<std::string> env{at.str()};
  if (!release_file.empty()) env.push_back("DILATANCY_TEST_HOLD_RELEASE=" + release_file);
  return env;
}

namespace {

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

}  // namespace

// The lines the engine writes (engine/src/protocol.cpp, hold_for_test).
std::size_t holds_in(const std::string& log) { return occurrences(log, "test hold: held at "); }
std::size_t releases_in(const std::string& log) { return occurrences(log, "test hold: released"); }

// ---- HTTP ---------------------------------------------------------------------------------

std::string Reply::header(const std::string& key) const {
  for (const auto& [k, v] : headers)
    if (strcasecmp(k.c_str(), key.c_str()) == 0) return v;
  return "";
}

std::string Reply::describe() const {
  if (status < 0) return "no answer (" + error + ")";
  std::string b = body.size() > 2000 ? body.substr(0, 2000) + "..." : body;
  return "HTTP " + std::to_string(status) + ": " + b;
}

Api::Api(int port, std::string token)
    : port_(port), token_(std::move(token)), client_(std::make_unique<httplib::Client>("127.0.0.1", port)) {
  client_->set_connection_timeout(5, 0);
  client_->set_read_timeout(30, 0);
  client_->set_write_timeout(10, 0);
}

httplib::Headers Api::auth() const {
  httplib::Headers h;
  if (!token_.empty()) h.emplace("Authorization", "Bearer " + token_);
  return h;
}

Reply Api::wrap(const httplib::Result& r) {
  Reply out;
  if (!r) {
    out.error = httplib::to_string(r.error());
    out.json = Json(Json::value_t::discarded);
    return out;
  }
  out.status = r->status;
  out.body = r->body;
  out.headers = r->headers;
  out.json = Json::parse(out.body, nullptr, /*allow_exceptions=*/false);
  return out;
}

Reply Api::get(const std::string& path) { return wrap(client_->Get(path.c_str(), auth())); }

Reply Api::post(const std::string& path, const Json& body) {
  return post_raw(path, body.dump(), "application/json");
}

Reply Api::post_raw(const std::string& path, const std::string& body, const std::string& content_type) {
  return wrap(client_->Post(path.c_str(), auth(), body, content_type.c_str()));
}

Reply Api::patch(const std::string& path, const Json& body) {
  return wrap(client_->Patch(path.c_str(), auth(), body.dump(), "application/json"));
}

Reply Api::patch_raw(const std::string& path, const std::string& body) {
  return wrap(client_->Patch(path.c_str(), auth(), body, "application/json"));
}

Reply Api::del(const std::string& path) { return wrap(client_->Delete(path.c_str(), auth())); }

Json Api::get_ok(const std::string& path) {
  Reply r = get(path);
  if (r.status != 200 || !r.is_json()) throw std::runtime_error("GET " + path + " -> " + r.describe());
  return r.json;
}

Json Api::post_ok(const std::string& path, const Json& body, int expected_status) {
  Reply r = post(path, body);
  if (r.status != expected_status || !r.is_json())
    throw std::runtime_error("POST " + path + " " + body.dump() + " -> " + r.describe() +
                             " (expected " + std::to_string(expected_status) + ")");
  return r.json;
}

// ---- the service --------------------------------------------------------------------------

void Server::wait_ready(std::chrono::milliseconds timeout, const std::string& token) {
  const auto t0 = Clock::now();
  const bool got_port = wait_until([&] {
    if (!child_->running()) return true;
    const std::string text = read_file(port_file_);
    if (text.empty() || text.back() != '\n') return false;
    port_ = std::atoi(text.c_str());
    return port_ > 0;
  }, timeout);
  if (!child_->running())
    throw std::runtime_error("dilatancy-server " + describe_status(*child_->status()) +
                             " before it was ready; log:\n" + tail(child_->log(), 40));
  if (!got_port || port_ <= 0)
    throw std::runtime_error("dilatancy-server wrote no port to " + port_file_ + " within the timeout; log:\n" +
                             tail(child_->log(), 40));
  api_ = std::make_unique<Api>(port_, token);
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(timeout - (Clock::now() - t0));
  Reply last;
  const bool healthy = wait_until([&] {
    last = api_->get("/api/health");
    return last.status == 200 || !child_->running();
  }, std::max(left, std::chrono::milliseconds(2000)), 100ms);
  if (!healthy || last.status != 200)
    throw std::runtime_error("dilatancy-server on port " + std::to_string(port_) +
                             " did not answer /api/health: " + last.describe() + "; log:\n" +
                             tail(child_->log(), 40));
}

void ServiceTest::SetUp() {
  // Orphans (the local workers of a server that was killed) come back to us, so TearDown can
  // find and reap every descendant.
  prctl(PR_SET_CHILD_SUBREAPER, 1);
  ::signal(SIGPIPE, SIG_IGN);
}

void ServiceTest::TearDown() {
  const bool failed = HasFailure();
  if (failed) {
    for (auto& s : servers_)
      std::fprintf(stderr, "---- %s (pid %d) log tail ----\n%s\n", s->proc().name().c_str(),
                   s->pid(), tail(s->proc().log(), 30).c_str());
    for (auto& c : children_)
      std::fprintf(stderr, "---- %s (pid %d) log tail ----\n%s\n", c->name().c_str(), c->pid(),
                   tail(c->log(), 15).c_str());
  }
  // Standalone workers, then each server and then its local workers (killed after it, so it
  // cannot restart them).
  for (auto& c : children_) c->kill_and_reap();
  for (auto& s : servers_) {
    const std::vector<pid_t> workers = s->proc().running() ? s->worker_pids() : std::vector<pid_t>{};
    s->proc().kill_and_reap();
    for (pid_t w : workers) ::kill(w, SIGKILL);
  }
  // Whatever is left among our descendants: adopted orphans.
  wait_until([&] {
    for (pid_t p : children_of(getpid())) ::kill(p, SIGKILL);
    while (waitpid(-1, nullptr, WNOHANG) > 0) {
    }
    return children_of(getpid()).empty();
  }, 10s, 20ms);
  servers_.clear();
  children_.clear();
}

Server& ServiceTest::start_server(const ServerOptions& o, const std::string& db) {
  const int k = ++spawned_;
  const std::string port_file = dir_ / ("port-" + std::to_string(k));
  std::vector<std::string> argv{server_bin(), "--db", db.empty() ? db_path() : db, "--port", std::to_string(o.port),
                                "--port-file", port_file, "--workers", std::to_string(o.workers),
                                "--lease-s", [&] {
                                  std::ostringstream s;
                                  s << o.lease_s;
                                  return s.str();
                                }(),
                                "--quiet"};
  if (!o.token.empty()) argv.insert(argv.end(), {"--token", o.token});
  if (!o.host.empty()) argv.insert(argv.end(), {"--host", o.host});
  argv.insert(argv.end(), o.extra.begin(), o.extra.end());
  auto child = std::make_unique<Child>("server-" + std::to_string(k), argv,
                                       dir_ / ("server-" + std::to_string(k) + ".log"), o.env);
  servers_.push_back(std::make_unique<Server>(std::move(child), port_file));
  Server& s = *servers_.back();
  s.wait_ready(20s, o.token);
  if (o.port != 0 && s.port() != o.port)
    throw std::runtime_error("dilatancy-server was asked for port " + std::to_string(o.port) +
                             " but wrote " + std::to_string(s.port()) + " to " + port_file);
  return s;
}

Child& ServiceTest::spawn_server_raw(const std::vector<std::string>& args, const std::string& tag) {
  std::vector<std::string> argv{server_bin()};
  argv.insert(argv.end(), args.begin(), args.end());
  children_.push_back(std::make_unique<Child>(tag, argv, dir_ / (tag + ".log")));
  return *children_.back();
}

Child& ServiceTest::start_worker(const Server& server, const std::string& id,
                                 const std::vector<std::string>& extra, const std::vector<std::string>& env) {
  std::vector<std::string> argv{worker_bin(), "--server", server.url(), "--id", id, "--poll-s", "0.2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  children_.push_back(std::make_unique<Child>("worker-" + id, argv, dir_ / ("worker-" + id + ".log"), env));
  return *children_.back();
}

// ---- sweeps -------------------------------------------------------------------------------

Json tiny_params() {
  return {{"n", 64}, {"frequency", 0.01}, {"transient_cycles", 1}, {"measured_cycles", 2},
          {"samples_per_cycle", 10}, {"growth_steps", 1000}};
}

Json medium_params() {
  return {{"n", 400}, {"frequency", 5e-4}, {"transient_cycles", 2}, {"measured_cycles", 4},
          {"samples_per_cycle", 10}, {"growth_steps", 1000}};
}

Json slow_params() {
  return {{"n", 400}, {"frequency", 2e-4}, {"transient_cycles", 2}, {"measured_cycles", 4},
          {"samples_per_cycle", 10}, {"growth_steps", 1000}};
}

Json submit(Api& api, const Json& body) { return api.post_ok("/api/sweeps", body, 201); }

Json sweep(Api& api, long long id) { return api.get_ok("/api/sweeps/" + std::to_string(id)); }

Json job(Api& api, long long id) { return api.get_ok("/api/jobs/" + std::to_string(id)); }

std::vector<Json> sweep_jobs(Api& api, long long id, const std::string& state) {
  std::vector<Json> out;
  for (int page = 0; page < 1000; ++page) {
    std::string path = "/api/sweeps/" + std::to_string(id) + "/jobs?limit=1000&offset=" +
                       std::to_string(out.size());
    if (!state.empty()) path += "&state=" + state;
    const Json j = api.get_ok(path);
    const auto& jobs = j.at("jobs");
    for (const auto& x : jobs) out.push_back(x);
    if (jobs.empty() || out.size() >= j.at("total").get<std::size_t>()) return out;
  }
  throw std::runtime_error("sweep_jobs: too many pages");
}

std::vector<Json> results(Api& api, const std::string& query) {
  std::vector<Json> out;
  for (int page = 0; page < 1000; ++page) {
    std::string path = "/api/results?limit=1000&offset=" + std::to_string(out.size());
    if (!query.empty()) path += "&" + query;
    const Json j = api.get_ok(path);
    for (const auto& x : j.at("results")) out.push_back(x);
    if (j.at("next_offset").is_null()) return out;
    if (j.at("next_offset").get<std::size_t>() != out.size())
      throw std::runtime_error("results: next_offset " + j.at("next_offset").dump() + " after " +
                               std::to_string(out.size()) + " rows");
  }
  throw std::runtime_error("results: too many pages");
}

Json wait_sweep_state(Api& api, long long id, const std::string& state,
                      std::chrono::milliseconds timeout) {
  Json last;
  const bool ok = wait_until([&] {
    last = sweep(api, id);
    return last.at("state") == state;
  }, timeout, 100ms);
  if (!ok)
    throw std::runtime_error("sweep " + std::to_string(id) + " did not reach state " + state +
                             " within " + std::to_string(timeout.count()) + " ms; last: " + last.dump());
  return last;
}

bool finite_number(const Json& j) { return j.is_number() && std::isfinite(j.get<double>()); }

Json at_time(double unix_seconds) { return unix_seconds; }

bool is_unix_time(const Json& j) { return finite_number(j) && j.get<double>() > 1e9; }

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
      any = true;
    } else if (c == '\r') {
      // CRLF line ends are fine
    } else if (c == '\n') {
      row.push_back(std::move(cell));
      cell.clear();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
    } else {
      cell += c;
      any = true;
    }
  }
  if (any || !cell.empty()) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace svc
