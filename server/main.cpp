// dilatancy-server: the sweep service (API.md). Owns the SQLite file, serves the REST API and
// the page, and supervises the local workers.
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "command_line.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/version.hpp"
#include "events.hpp"
#include "flag_values.hpp"
#include "http_guard.hpp"
#include "log_line.hpp"
#include "routes.hpp"
#include "service.hpp"
#include "store.hpp"
#include "supervisor.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dilatancy::service;

struct Options {
  std::string db = "dilatancy-data/dilatancy.sqlite";
  std::string host = "127.0.0.1";
  int port = 8080;
  int workers = -1;  // -1: one per core, or per --worker-threads cores
  int worker_threads = 1;  // each local worker's --threads
  std::string token;
  double lease_s = 30;
  int max_attempts = 3;
  std::string web_dir = DILATANCY_WEB_DIR;
  std::string port_file;
  std::string worker_bin;
  std::string public_url;  // empty: http://HOST:PORT as bound
  bool quiet = false;
  bool list_routes = false;
  bool private_reads = false;
  bool max_connections_given = false;
  HttpLimits http;
  int max_streams = 1024;
  int event_ring = 2000;
};

using dilatancy::command_line::UsageError;
namespace cl = dilatancy::command_line;

const char* kDescription =
    "The sweep service (server/API.md): owns the SQLite file, serves the REST API and the page, "
    "and supervises the local workers.";

// Reads the line into `o`; nothing (after printing the help or the version) when one was asked.
std::optional<Options> parse(int argc, char** argv) {
  Options o;
  CLI::App app(kDescription, "dilatancy-server");
  cl::configure(app, "dilatancy-server [options]");
  app.add_option("--db", o.db, "SQLite file (the folder is created)")
      ->check(cl::file_name())
      ->type_name("PATH")
      ->capture_default_str();
  app.add_option("--host", o.host, "address to listen on (anything but loopback needs --token)")
      ->check(cl::not_empty())
      ->type_name("HOST")
      ->capture_default_str();
  cl::add_number(app, "--port", o.port, {.min = 0, .max = 65535, .integer = true}, "port (0 picks a free one)");
  cl::add_number(app, "--workers", o.workers, {.min = 0, .max = 1024, .integer = true}, "local workers (0: none)")
      ->default_str("one per core, or per T cores with --worker-threads T");
  cl::add_number(app, "--worker-threads", o.worker_threads,
                 {.min = 1, .max = dilatancy::kMaxThreads, .integer = true},
                 "threads for each job of the local workers (dilatancy-worker --threads T): for large N, "
                 "where one job on T cores beats T jobs");
  // An empty --token "" is allowed: it overrides DILATANCY_TOKEN with no token.
  app.add_option("--token", o.token,
                 "token every state-changing request must carry (Authorization: Bearer T)")
      ->envname("DILATANCY_TOKEN")
      ->type_name("T");
  cl::add_number(app, "--lease-s", o.lease_s, {.min = 1, .max = 86400, .what = "a number of seconds"},
                 "seconds a claim lasts without a heartbeat")
      ->type_name("S");
  cl::add_number(app, "--max-attempts", o.max_attempts, {.min = 1, .max = 100, .integer = true},
                 "claims of a job before it fails");
  app.add_option("--web", o.web_dir,
                 "folder served at / (default: the source tree's web/); plotly.js is served from "
                 "DIR/../node_modules/plotly.js-dist-min at /vendor/plotly")
      ->check(cl::file_name("a directory"))
      ->type_name("DIR");
  app.add_option("--port-file", o.port_file, "write the port here once listening")
      ->check(cl::file_name())
      ->type_name("PATH");
  app.add_option("--worker-bin", o.worker_bin, "the dilatancy-worker to start (default: beside this program)")
      ->check(cl::file_name())
      ->type_name("PATH");
  app.add_option("--public-url", o.public_url,
                 "the server as Slurm pilots on compute nodes reach it (default http://HOST:PORT as "
                 "bound); pilot scripts and logs go to DB_DIR/slurm/")
      ->check(cl::not_empty())
      ->type_name("URL");
  app.add_flag("--private", o.private_reads,
               "the token is needed for reads too (GET /api/...), for servers on shared login nodes; "
               "the page asks for it once per tab");
  const CLI::Option* max_connections =
      cl::add_number(app, "--max-connections", o.http.max_connections, {.min = 16, .max = 65536, .integer = true},
                     "open connections; beyond it new ones get 503 with Retry-After; the last 64 serve "
                     "the worker routes only");
  cl::add_number(app, "--max-streams", o.max_streams, {.min = 0, .max = 65536, .integer = true},
                 "open GET /api/events streams, at most --max-connections - 64; beyond it 503 with Retry-After");
  cl::add_number(app, "--event-ring", o.event_ring, {.min = 16, .max = 1000000, .integer = true},
                 "events kept for readers that reconnect (Last-Event-ID); a reader further behind is "
                 "told to resync");
  cl::add_number(app, "--request-timeout-s", o.http.request_timeout_s,
                 {.min = 1, .max = 3600, .what = "a number of seconds"},
                 "seconds to receive one request, head and body; a slower client gets 408 and is "
                 "disconnected")
      ->type_name("S");
  app.add_flag("--quiet", o.quiet, "only errors on stderr");
  app.add_flag("--list-routes", o.list_routes,
               "print the API's routes as installed, one JSON object {\"method\", \"pattern\"} a line, and exit "
               "(tests/api holds schema/openapi.yaml to them)");
  const CLI::Option* version = app.add_flag("--version")->description("engine version, git commit and build type");

  const cl::Parsed parsed = cl::parse(app, argc, argv, {version});
  if (parsed.help) {
    std::cout << parsed.help_text;
    return std::nullopt;
  }
  if (parsed.answered) {
    std::cout << "dilatancy-server " << dilatancy::build_info().version << " (" << dilatancy::build_info().git_commit
              << ", " << dilatancy::build_info().build_type << ")\n";
    return std::nullopt;
  }
  o.max_connections_given = max_connections->count() > 0;
  if (o.http.worker_reserve > o.http.max_connections / 4) o.http.worker_reserve = o.http.max_connections / 4;
  const int stream_room = o.http.max_connections - o.http.worker_reserve;
  if (o.max_streams > stream_room)
    throw UsageError("--max-streams: must be at most --max-connections minus the worker reserve (" +
                     std::to_string(stream_room) + "), got " + std::to_string(o.max_streams));
  return o;
}

// Each connection is a descriptor; the soft limit (often 1024) is raised to what the
// connection cap needs, within the hard limit.
void raise_descriptor_limit(Options& o) {
  rlimit lim{};
  if (getrlimit(RLIMIT_NOFILE, &lim) != 0) return;
  const rlim_t need = static_cast<rlim_t>(o.http.max_connections) + 256;  // + database, logs, workers
  if (lim.rlim_cur < need) {
    lim.rlim_cur = std::min(need, lim.rlim_max);
    setrlimit(RLIMIT_NOFILE, &lim);
    getrlimit(RLIMIT_NOFILE, &lim);
  }
  if (lim.rlim_cur >= need) return;
  const int fits = static_cast<int>(lim.rlim_cur) - 256;
  if (o.max_connections_given || fits < 16)
    throw UsageError("--max-connections: " + std::to_string(o.http.max_connections) +
                     " needs " + std::to_string(need) + " file descriptors; this process may open " +
                     std::to_string(lim.rlim_cur) + " (ulimit -n)");
  log_line("%d connections at most (ulimit -n is %llu)", fits,
               static_cast<unsigned long long>(lim.rlim_cur));
  o.http.max_connections = fits;
  o.max_streams = std::min(o.max_streams, fits - o.http.worker_reserve);
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

void write_port_file(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << port << "\n";
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    auto parsed = parse(argc, argv);
    if (!parsed) return 0;
    o = *parsed;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "dilatancy-server: %s\n", e.what());
    return 2;
  }
  if (!is_loopback(o.host) && o.token.empty()) {
    std::fprintf(stderr,
                 "dilatancy-server: refusing to listen on %s without a token: anyone who can reach it could "
                 "change the queue. Give --token T (or DILATANCY_TOKEN), or listen on 127.0.0.1.\n",
                 o.host.c_str());
    return 2;
  }
  if (o.private_reads && o.token.empty()) {
    std::fprintf(stderr, "dilatancy-server: --private needs a token (--token T or DILATANCY_TOKEN)\n");
    return 2;
  }
  try {
    raise_descriptor_limit(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "dilatancy-server: %s\n", e.what());
    return 2;
  }
  if (o.workers < 0)
    o.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency() / static_cast<unsigned>(o.worker_threads)));

  // SIGINT/SIGTERM go to one thread that stops everything in order; block them everywhere
  // else before any thread starts.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    const fs::path db(o.db);
    if (db.has_parent_path()) fs::create_directories(db.parent_path());
    Store store(o.db);
    EventHub events(static_cast<std::size_t>(o.event_ring));
    Service service(store, events, ServiceConfig{o.lease_s, o.max_attempts, o.workers});
    service.fill_in_estimates();
    service.resume_refinements();  // a round a killed server left unplanned

    GuardedServer server(o.http);
    fs::path web = fs::absolute(o.web_dir).lexically_normal();
    if (!web.has_filename()) web = web.parent_path();  // "web/"
    const fs::path plotly = web.parent_path() / "node_modules" / "plotly.js-dist-min";
    RouteOptions routes;
    routes.token = o.token;
    routes.private_reads = o.private_reads;
    routes.web_dir = o.web_dir;
    routes.plotly_dir = plotly.string();
    routes.max_streams = o.max_streams;
    routes.retry_after_s = o.http.retry_after_s;
    routes.http_status = [&server] {
      const HttpCounters c = server.counters();
      return nlohmann::json{{"connections",
                             {{"open", c.open},
                              {"max", server.limits().max_connections},
                              {"served", c.served},
                              {"refused", c.refused},
                              {"timed_out", c.timed_out}}}};
    };
    const std::vector<InstalledRoute> installed = install_routes(server, service, events, routes);
    if (o.list_routes) {
      for (const InstalledRoute& r : installed)
        std::cout << nlohmann::json{{"method", r.method}, {"pattern", r.pattern}}.dump() << "\n";
      return 0;
    }

    int port = o.port;
    if (port == 0) {
      port = server.bind_to_any_port(o.host);
      if (port < 0) throw std::runtime_error("cannot bind " + o.host);
    } else if (!server.bind_to_port(o.host, port)) {
      throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(port) +
                               " (in use? try --port 0 for a free one)");
    }
    server.widen_backlog();

    std::atomic<bool> stopping{false};
    std::thread reaper([&] {
      // Leases are checked four times per lease, at least once a second.
      const auto period = std::chrono::duration<double>(std::min(1.0, o.lease_s / 4));
      auto next = std::chrono::steady_clock::now();
      auto next_refinement = next + std::chrono::seconds(5);  // rounds missed by their trigger
      while (!stopping) {
        if (std::chrono::steady_clock::now() >= next) {
          try {
            service.expire_leases();
          } catch (const std::exception& e) {
            log_line("lease check failed: %s", e.what());
          }
          next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        }
        if (std::chrono::steady_clock::now() >= next_refinement) {
          try {
            service.resume_refinements();
          } catch (const std::exception& e) {
            log_line("refinement check failed: %s", e.what());
          }
          next_refinement = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });

    const std::string url_host = o.host == "0.0.0.0" ? "127.0.0.1" : o.host;
    WorkerCommand command;
    command.program = o.worker_bin.empty() ? (self_dir() / "dilatancy-worker").string() : o.worker_bin;
    command.args = {"--server", "http://" + url_host + ":" + std::to_string(port)};
    if (o.quiet) command.args.push_back("--quiet");
    if (o.worker_threads > 1) command.args.insert(command.args.end(), {"--threads", std::to_string(o.worker_threads)});
    command.token = o.token;
    Supervisor supervisor(command, o.workers, o.quiet);
    service.set_pilot_defaults(PilotDefaults{
        o.public_url.empty() ? "http://" + url_host + ":" + std::to_string(port) : o.public_url, o.token,
        (fs::absolute(db).parent_path() / "slurm").lexically_normal().string(), fs::absolute(command.program).string()});

    std::atomic<bool> signalled{false};
    std::thread signals([&] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      signalled = true;
      if (stopping) return;
      if (!o.quiet) log_line("stopping (signal %d)", sig);
      // Workers first, while the API still answers: they release their running jobs.
      supervisor.stop(5.0);
      events.close();
      server.stop();
    });

    std::printf("dilatancy-server listening on http://%s:%d\n", url_host.c_str(), port);
    std::fflush(stdout);
    if (!o.port_file.empty()) write_port_file(o.port_file, port);
    supervisor.start();

    const bool ok = server.listen_after_bind();
    stopping = true;
    reaper.join();
    // listen ended on its own (not through a signal): wake the signal thread.
    if (!signalled) pthread_kill(signals.native_handle(), SIGTERM);
    signals.join();
    supervisor.stop(5.0);
    if (!o.quiet) log_line("stopped");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    log_line("%s", e.what());
    return 1;
  }
}
