#include "job_runner.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <condition_variable>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"
#include "engine_json.hpp"
#include "stop_signal.hpp"

namespace dilatancy::worker {

namespace {

// Short: a heartbeat is tiny, and the caller joins this thread after the engine is done.
constexpr Timeouts kHeartbeatTimeouts{2, 5};
// How often the calling thread looks at the stop signal while the engine runs.
constexpr auto kWatchInterval = std::chrono::milliseconds(50);

// What a heartbeat reports: ProtocolProgress without its per-cycle history.
struct LatestProgress {
  std::string phase = "growth";  // the engine's first report comes at the end of growth
  double cycle = 0;
  int cycles_total = 0;
  double fraction = 0;
  double phi = std::numeric_limits<double>::quiet_NaN();  // unknown until the first report
  std::vector<double> phi_cycles;  // φ at the end of each shear cycle so far
};

// Shared by the three threads. Held by shared_ptr so that a thread left running at exit
// (interrupted) never outlives what it touches.
struct Shared {
  std::mutex m;
  std::condition_variable cv;
  LatestProgress progress;
  std::atomic<bool> stop{false};  // the engine's progress callback returns !stop
  bool engine_done = false;       // `outcome` is set
  bool abandoned = false;         // the server said stop; `reason` says why
  std::string reason;
  bool heartbeats_over = false;
  JobOutcome outcome;
};

// CPU seconds of the calling thread: the engine's cost figure, steadier than wall time on a
// shared machine (a job waiting for a core costs wall time, not CPU time).
double thread_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json progress_json(const LatestProgress& p) {
  return {{"phase", p.phase},
          {"cycle", number_or_null(p.cycle)},
          {"cycles_total", p.cycles_total},
          {"fraction", number_or_null(p.fraction)},
          {"phi", number_or_null(p.phi)},
          {"phi_cycles", p.phi_cycles}};
}

JobOutcome failure(const std::exception& e, bool retryable) {
  JobOutcome out;
  out.kind = JobOutcome::Kind::failed;
  out.error = json::error_json(e);
  out.retryable = retryable;
  return out;
}

// Bad parameters and an unstable integration fail the same way on every machine; anything
// else (out of memory, a bug that depends on the host) may go better elsewhere.
JobOutcome failure_of(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const InvalidParameter& e) {
    return failure(e, false);
  } catch (const UnstableRun& e) {
    return failure(e, false);
  } catch (const std::exception& e) {
    return failure(e, true);
  } catch (...) {
    return failure(std::runtime_error("unknown exception"), true);
  }
}

void run_engine(std::shared_ptr<Shared> sh, ProtocolParams params, std::string host) {
  JobOutcome out;
  const double started_at = unix_now();
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  try {
    const ProtocolResult r = run_protocol(params, [sh](const ProtocolProgress& p) {
      std::lock_guard lock(sh->m);
      LatestProgress& latest = sh->progress;
      latest.phase = p.phase;
      latest.cycle = p.cycle;
      latest.cycles_total = p.cycles_total;
      latest.fraction = p.fraction;
      latest.phi = p.phi;
      // Called every sample: copy the per-cycle history only when it has grown.
      if (p.phi_cycles.size() != latest.phi_cycles.size()) latest.phi_cycles = p.phi_cycles;
      return !sh->stop.load();
    });
    out.kind = JobOutcome::Kind::done;
    out.result = json::to_json(r);
    out.snapshot = json::dump_json(r.final_state, r.shear_effects, r.final_settings);
    out.wall_time_s = elapsed();
    out.provenance = {{"host", host},
                      {"started_at", started_at},
                      {"finished_at", unix_now()},
                      {"wall_time_s", out.wall_time_s},
                      {"cpu_time_s", number_or_null(thread_cpu_seconds() - cpu0)},
                      {"engine", json::engine_json()}};
  } catch (const Cancelled&) {
    out.kind = JobOutcome::Kind::abandoned;  // only our stop flag cancels
  } catch (...) {
    out = failure_of(std::current_exception());
    out.wall_time_s = elapsed();
  }
  {
    std::lock_guard lock(sh->m);
    sh->outcome = std::move(out);
    sh->engine_done = true;
  }
  sh->cv.notify_all();
}

void send_heartbeats(std::shared_ptr<Shared> sh, ClaimedJob job, Connection connection, Log log) {
  ServerClient client(std::move(connection), kHeartbeatTimeouts);
  const auto interval = std::chrono::milliseconds(std::llround(job.heartbeat_s * 1000));
  std::unique_lock lock(sh->m);
  const auto over = [&] { return sh->heartbeats_over || sh->engine_done; };
  int failures = 0;  // in a row
  while (!sh->cv.wait_for(lock, interval, over)) {
    const nlohmann::json progress = progress_json(sh->progress);
    lock.unlock();
    const Reply r = client.post_job(job, "heartbeat", {{"progress", progress}});
    lock.lock();
    if (over()) return;
    const bool told_to_stop = r.ok() && r.body.is_object() && r.body.contains("continue") &&
                              r.body["continue"].is_boolean() && !r.body["continue"].get<bool>();
    // 404: the server no longer knows the job, so nobody wants its result either.
    if (told_to_stop || r.status == 404) {
      sh->abandoned = true;
      sh->reason = told_to_stop ? r.body.value("reason", std::string("no reason given")) : r.describe();
      sh->stop = true;
      log.info("job " + job.id + " stopped by the server (" + sh->reason + ")");
      lock.unlock();
      sh->cv.notify_all();
      return;
    }
    // Anything else: keep running and keep trying. The result is accepted even after the
    // lease is lost, so a server that is briefly away costs nothing. One line when the
    // heartbeats start failing and one when they get through again, not one per heartbeat.
    if (r.ok()) {
      if (failures > 0)
        log.info("heartbeat of job " + job.id + " answered again after " + std::to_string(failures) +
                 " failed");
      failures = 0;
    } else if (failures++ == 0) {
      const std::string line = "heartbeat of job " + job.id + " failed (" + r.describe() + "); running on";
      r.status == 0 ? log.info(line) : log.error(line);
    }
  }
}

}  // namespace

JobOutcome run_job(const ClaimedJob& job, const Connection& connection, const std::string& host,
                   const Log& log) {
  ProtocolParams params;
  try {
    params = json::protocol_params_from_json(job.params);
    validate(params);
  } catch (...) {
    return failure_of(std::current_exception());
  }

  auto sh = std::make_shared<Shared>();
  sh->progress.cycles_total = params.transient_cycles + params.measured_cycles;
  std::thread engine, heartbeats;
  {
    const StopSignalsBlocked blocked;  // the signals stay with this thread
    engine = std::thread(run_engine, sh, params, host);
    heartbeats = std::thread(send_heartbeats, sh, job, connection, log);
  }

  std::unique_lock lock(sh->m);
  while (!sh->engine_done) {
    if (stop_requested()) {
      // Not waiting for the engine: it looks at the stop flag only between phases' chunks
      // (seconds apart for large N), and whoever sent the signal wants us gone now.
      sh->stop = true;
      sh->heartbeats_over = true;
      JobOutcome out;
      out.kind = sh->abandoned ? JobOutcome::Kind::abandoned : JobOutcome::Kind::interrupted;
      out.reason = sh->reason;
      out.engine_still_running = true;
      lock.unlock();
      sh->cv.notify_all();
      engine.detach();
      heartbeats.detach();
      return out;
    }
    sh->cv.wait_for(lock, kWatchInterval);
  }
  sh->heartbeats_over = true;
  JobOutcome out = std::move(sh->outcome);
  if (out.kind == JobOutcome::Kind::abandoned) out.reason = sh->reason;
  lock.unlock();
  sh->cv.notify_all();
  engine.join();
  heartbeats.join();
  return out;
}

}  // namespace dilatancy::worker
