#pragma once
// End-to-end harness for the sweep service (server/API.md): the real dilatancy-server and
// dilatancy-worker binaries, a real SQLite file in a temporary folder, HTTP over loopback.
//
// Every wait is bounded, and ServiceTest::TearDown kills and reaps every process a test
// started (and, because the test process is a child subreaper, every orphan they left behind)
// even when an assertion failed half-way. Helpers that cannot go on throw std::runtime_error;
// GoogleTest reports the exception as the test's failure and TearDown still runs.
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

namespace svc {

using Json = nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const char* server_bin();
const char* worker_bin();

// ---- time ---------------------------------------------------------------------------------

// Polls pred every `every` until it is true or `timeout` passed; true when pred held.
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                std::chrono::milliseconds every = 50ms);

double seconds_since(Clock::time_point t0);

// ---- files --------------------------------------------------------------------------------

// A fresh folder under /tmp (mkdtemp), removed with everything in it on destruction, unless
// DILATANCY_KEEP_TEST_DIRS is set in the environment.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string read_file(const std::string& path);         // "" when unreadable
std::string tail(const std::string& text, std::size_t lines);
// Creates `path` (empty, or keeps it as it is); throws when it cannot. A hold's release file.
void create_file(const std::string& path);

// ---- processes ----------------------------------------------------------------------------

// One child started with fork/execv; stdout and stderr go to `log_path`, stdin is /dev/null.
// DILATANCY_TOKEN is removed from its environment; `env` ("NAME=VALUE") is added to it,
// replacing a variable of the same name. It gets PDEATHSIG SIGKILL, so a test process that
// dies (a ctest timeout) takes it along.
class Child {
 public:
  Child(std::string name, const std::vector<std::string>& argv, std::string log_path,
        const std::vector<std::string>& env = {});
  ~Child();  // SIGKILL and reap
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  const std::string& log_path() const { return log_path_; }
  std::string log() const { return read_file(log_path_); }

  bool running();                     // reaps it when it has exited
  void signal(int sig);               // no-op once reaped
  // Waits for the exit; the raw waitpid status, or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  std::optional<int> status() const { return reaped_ ? std::optional<int>(status_) : std::nullopt; }
  void kill_and_reap();               // SIGKILL, then waits (bounded) for the exit

 private:
  bool try_reap();
  std::string name_, log_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

std::string describe_status(int status);  // "exited 0", "killed by signal 9"

// /proc/PID/stat: the state letter ('R', 'S', 'Z', ...) and the parent pid; nullopt when gone.
struct ProcStat {
  char state;
  pid_t ppid;
};
std::optional<ProcStat> proc_stat(pid_t pid);
std::string proc_cmdline(pid_t pid);  // arguments joined by spaces; "" when gone
// Gone: no /proc entry, or a zombie (reaped here when it is our child).
bool pid_gone(pid_t pid);
// Live (non-zombie) children of `parent` whose command line mentions `needle` (all if empty).
std::vector<pid_t> children_of(pid_t parent, const std::string& needle = "");

// A TCP port on 127.0.0.1 that nothing holds right now, for a server that must come back on
// the same address after a restart (ServerOptions::port). Picked below the kernel's ephemeral
// range when there is room there, so that no outgoing connection (of this test or of one
// running beside it) can take it while that server is down; else whatever bind(:0) gives.
// Throws when none is found.
int free_port();

// ---- the test hooks (dilatancy/test_hooks.hpp) ----------------------------------------------
// A test that needs a job still running at some moment holds its run there instead of
// counting on the run being slow: then no verdict depends on the engine's speed.

// "NAME=VALUE" for a worker's environment (start_worker's env, or ServerOptions::env for the
// local workers): each run holds at its first safe point at `fraction` of its progress or
// beyond (writing a checkpoint there first when the worker checkpoints), until `release_file`
// exists; with no release file only a stop ends the hold (a kill, SIGTERM, a cancel).
std::vector<std::string> hold_env(double fraction, const std::string& release_file = "");
// In a log of workers (a standalone worker's, or a server's, where its local workers write):
// how many runs reached their hold ("test hold: held at ..."), and how many of them were let
// go on by the release file ("test hold: released"). A run is held now while the first count
// is ahead of the second.
std::size_t holds_in(const std::string& log);
std::size_t releases_in(const std::string& log);

// ---- HTTP ---------------------------------------------------------------------------------

struct Reply {
  int status = -1;        // -1: no answer (connection failed or timed out)
  std::string error;      // httplib's error when status is -1
  std::string body;
  Json json;              // the parsed body; discarded (is_discarded()) when it is not JSON
  httplib::Headers headers;

  std::string header(const std::string& key) const;
  bool is_json() const { return !json.is_discarded(); }
  std::string describe() const;  // "HTTP 400: {...}" for failure messages
};

class Api {
 public:
  explicit Api(int port, std::string token = "");
  int port() const { return port_; }
  void set_token(std::string token) { token_ = std::move(token); }

  Reply get(const std::string& path);
  Reply post(const std::string& path, const Json& body);
  Reply post_raw(const std::string& path, const std::string& body,
                 const std::string& content_type = "application/json");
  Reply patch(const std::string& path, const Json& body);
  Reply patch_raw(const std::string& path, const std::string& body);
  Reply del(const std::string& path);

  // Throwing shortcuts for the happy path: the JSON body of a reply with the expected status.
  Json get_ok(const std::string& path);
  Json post_ok(const std::string& path, const Json& body, int expected_status = 200);

 private:
  httplib::Headers auth() const;
  Reply wrap(const httplib::Result& r);
  int port_;
  std::string token_;
  std::unique_ptr<httplib::Client> client_;
};

// ---- the service --------------------------------------------------------------------------

struct ServerOptions {
  int workers = 0;
  double lease_s = 30;
  std::string token = {};            // --token when not empty
  std::string host = {};             // --host when not empty
  std::vector<std::string> extra = {};  // more flags
  int port = 0;                      // --port; 0 lets the server pick a free one
  std::vector<std::string> env = {};    // "NAME=VALUE" for the server and so its local workers
};

// A running dilatancy-server. The port is known once ready() returned.
class Server {
 public:
  Server(std::unique_ptr<Child> child, std::string port_file) : child_(std::move(child)), port_file_(std::move(port_file)) {}
  Child& proc() { return *child_; }
  pid_t pid() const { return child_->pid(); }
  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  Api& api() { return *api_; }
  // Waits (bounded) for the port file and a 200 from /api/health; throws with the log on failure.
  void wait_ready(std::chrono::milliseconds timeout, const std::string& token);
  // Local workers: live children of the server running dilatancy-worker.
  std::vector<pid_t> worker_pids() const { return children_of(pid(), "dilatancy-worker"); }

 private:
  std::unique_ptr<Child> child_;
  std::string port_file_;
  int port_ = 0;
  std::unique_ptr<Api> api_;
};

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  std::string db_path() const { return dir_ / "db.sqlite"; }
  // Starts the server on db_path() (or `db`), waits until it answers; the returned reference
  // lives until the fixture ends (kill it with stop_server / its proc()).
  Server& start_server(const ServerOptions& options = {}, const std::string& db = "");
  // Starts the server without waiting for it (for the refusal tests).
  Child& spawn_server_raw(const std::vector<std::string>& args, const std::string& tag);
  // A standalone worker: dilatancy-worker --server URL --id NAME --poll-s 0.2 [extra...]
  // `env`: "NAME=VALUE" added to its environment (the test hooks, dilatancy/test_hooks.hpp).
  Child& start_worker(const Server& server, const std::string& id,
                      const std::vector<std::string>& extra = {}, const std::vector<std::string>& env = {});

  TempDir dir_;
  std::vector<std::unique_ptr<Server>> servers_;
  std::vector<std::unique_ptr<Child>> children_;  // workers and raw servers
  int spawned_ = 0;
};

// ---- sweeps -------------------------------------------------------------------------------

// Engine parameters on top of preset "draft" (measured on one core of the development box).
Json tiny_params();    // ~0.05 s a job
Json medium_params();  // ~1.5–2 s a job
Json slow_params();    // ~4 s a job

// POST /api/sweeps, expecting 201; the answer.
Json submit(Api& api, const Json& body);
Json sweep(Api& api, long long id);
Json job(Api& api, long long id);
// All jobs of a sweep (paged through), without results.
std::vector<Json> sweep_jobs(Api& api, long long id, const std::string& state = "");
// All rows of /api/results?QUERY (paged through with limit/offset).
std::vector<Json> results(Api& api, const std::string& query);
// Waits until the sweep's state is `state` (bounded); the last summary. Throws on timeout.
Json wait_sweep_state(Api& api, long long id, const std::string& state,
                      std::chrono::milliseconds timeout);
bool finite_number(const Json& j);

// API.md: "Times (`*_at`) are Unix seconds (floating point)". The one place the tests write
// an `_at` value (fake worker provenance) ...
Json at_time(double unix_seconds);
// ... and the check of one the server wrote: a finite number, after 2001-09-09 (1e9 s).
bool is_unix_time(const Json& j);

// A minimal CSV reader (RFC 4180 quoting) for /api/results.csv.
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

}  // namespace svc
