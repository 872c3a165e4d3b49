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

#include "dilatancy/checkpoint.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"
#include "engine_json.hpp"
#include "stop_signal.hpp"

namespace dilatancy::worker {

namespace {

// Short: a heartbeat is tiny, and the caller joins this thread after the engine is done.
constexpr Timeouts kHeartbeatTimeouts{2, 5};
// Checkpoints are larger (about 1 MB for N = 4000): their own client and thread, so that an
// upload never holds up a heartbeat.
constexpr Timeouts kCheckpointTimeouts{5, 120};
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
  nlohmann::json resumed_from;     // {"step", "fraction", "position"} of the checkpoint resumed
  std::string resume_refused;      // why the checkpoint the claim named was not used
};

// A checkpoint the engine wrote, waiting to be uploaded.
struct PendingCheckpoint {
  std::string bytes, position;
  long long step = 0;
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
  // Checkpoints: the engine thread leaves the latest in `pending` for the uploader thread;
  // asked for a final one (`final_requested`), it leaves it in `final_checkpoint` and stops.
  std::optional<PendingCheckpoint> pending, final_checkpoint;
  std::atomic<bool> final_requested{false};
  std::chrono::steady_clock::time_point last_checkpoint = std::chrono::steady_clock::now();  // engine thread
};

// CPU seconds of the calling thread: the engine's cost figure, steadier than wall time on a
// shared machine (a job waiting for a core costs wall time, not CPU time).
// With a team of threads (--threads) the whole process's: the team's members are its threads
// too, and the worker's own threads cost next to nothing.
double cpu_seconds(bool whole_process) {
  timespec ts{};
  if (clock_gettime(whole_process ? CLOCK_PROCESS_CPUTIME_ID : CLOCK_THREAD_CPUTIME_ID, &ts) != 0)
    return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json progress_json(const LatestProgress& p) {
  nlohmann::json out = {{"phase", p.phase},
                        {"cycle", number_or_null(p.cycle)},
                        {"cycles_total", p.cycles_total},
                        {"fraction", number_or_null(p.fraction)},
                        {"phi", number_or_null(p.phi)},
                        {"phi_cycles", p.phi_cycles}};
  if (!p.resumed_from.is_null()) out["resumed_from"] = p.resumed_from;
  if (!p.resume_refused.empty()) out["resume_refused"] = p.resume_refused.substr(0, 1000);
  return out;
}

Reply upload_checkpoint(ServerClient& client, const ClaimedJob& job, const PendingCheckpoint& c) {
  return client.post_job(job, "checkpoint", {{"checkpoint", base64_encode(c.bytes)}});
}

// The claim's checkpoint, fetched, decoded and checked; nothing (and the reason in `progress`
// and the log) when it cannot be used, and the job starts from zero.
std::shared_ptr<const ProtocolCheckpoint> fetch_checkpoint(const ClaimedJob& job, const Connection& connection,
                                                           const ProtocolParams& params, LatestProgress& progress,
                                                           const Log& log) {
  const std::string url = job.checkpoint.value("url", std::string());
  ServerClient client(connection, kCheckpointTimeouts);
  std::string bytes;
  const Reply r = client.get_bytes(url, bytes);
  std::string why;
  if (!r.ok()) {
    why = "cannot fetch " + url + ": " + r.describe();
  } else {
    try {
      auto c = std::make_shared<ProtocolCheckpoint>(decode_checkpoint(bytes));
      std::string note;
      check_resumable(*c, params, &note);
      if (!note.empty()) log.info("job " + job.id + ": " + note);
      progress.resumed_from = {{"step", c->state.step},
                               {"fraction", number_or_null(c->cursor.progress_fraction)},
                               {"position", c->where()}};
      progress.fraction = c->cursor.progress_fraction;
      progress.phase = phase_name(c->cursor.phase);
      log.info("job " + job.id + ": resuming from its checkpoint (" + c->where() + ", " +
               std::to_string(bytes.size()) + " bytes)");
      return c;
    } catch (const CheckpointError& e) {
      why = e.what();
    }
  }
  log.error("job " + job.id + ": checkpoint refused (" + why + "); starting from zero");
  progress.resume_refused = why;
  return nullptr;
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

void run_engine(std::shared_ptr<Shared> sh, ProtocolParams params, std::string host,
                std::shared_ptr<const ProtocolCheckpoint> resume, double checkpoint_every_s, bool checkpoints,
                int threads, TestHooks test_hooks) {
  JobOutcome out;
  const double started_at = unix_now();
  const auto t0 = std::chrono::steady_clock::now();
  const bool team = threads > 1;
  const double cpu0 = cpu_seconds(team);
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  try {
    RunControl control;
    control.progress = [sh](const ProtocolProgress& p) {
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
    };
    control.resume = resume.get();
    control.threads = threads;
    control.test = test_hooks;  // tests only: DILATANCY_TEST_* (test_hooks.hpp)
    if (checkpoints) {
      control.checkpoint_due = [sh, checkpoint_every_s] {
        if (sh->final_requested.load()) return true;
        return checkpoint_every_s > 0 &&
               std::chrono::duration<double>(std::chrono::steady_clock::now() - sh->last_checkpoint).count() >=
                   checkpoint_every_s;
      };
      control.checkpoint = [sh](const ProtocolCheckpoint& c) {
        PendingCheckpoint p{encode_checkpoint(c), c.where(), c.state.step};
        sh->last_checkpoint = std::chrono::steady_clock::now();
        const bool final = sh->final_requested.load();
        {
          std::lock_guard lock(sh->m);
          (final ? sh->final_checkpoint : sh->pending) = std::move(p);
        }
        sh->cv.notify_all();
        return !final;  // after the final one the engine stops (Cancelled)
      };
    }
    const ProtocolResult r = run_protocol(params, control);
    out.kind = JobOutcome::Kind::done;
    out.result = json::to_json(r);
    out.snapshot = json::dump_json(r.final_state, r.shear_effects, r.final_settings);
    // The result, its series and the snapshot travel in one body of at most 64 MiB
    // (server/routes.hpp): a snapshot over 32 MiB (N above about 10^5 disks) is left out, so
    // that the result is stored all the same (the job then has no snapshot).
    if (out.snapshot.dump().size() > (std::size_t{32} << 20)) out.snapshot = nullptr;
    out.wall_time_s = elapsed();
    out.provenance = {{"host", host},
                      {"started_at", started_at},
                      {"finished_at", unix_now()},
                      {"wall_time_s", out.wall_time_s},
                      {"cpu_time_s", number_or_null(cpu_seconds(team) - cpu0)},
                      {"engine", json::engine_json()}};
  } catch (const Cancelled&) {
    // Only our stop flag cancels, or the final checkpoint's callback.
    std::lock_guard lock(sh->m);
    out.kind = sh->final_checkpoint ? JobOutcome::Kind::handed_off : JobOutcome::Kind::abandoned;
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
  // A resumed attempt (or one whose checkpoint was refused) says so at once, not a heartbeat
  // interval later: a short remainder may end before the first interval does.
  bool now = !sh->progress.resumed_from.is_null() || !sh->progress.resume_refused.empty();
  while (std::exchange(now, false) || !sh->cv.wait_for(lock, interval, over)) {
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

// Uploads the checkpoints the engine leaves in `pending` (only ever the latest) until the job
// ends. A failed upload is said once and the run goes on: the next one replaces it.
void send_checkpoints(std::shared_ptr<Shared> sh, ClaimedJob job, Connection connection, Log log) {
  ServerClient client(std::move(connection), kCheckpointTimeouts);
  std::unique_lock lock(sh->m);
  int failures = 0;  // in a row
  for (;;) {
    sh->cv.wait(lock, [&] { return sh->heartbeats_over || sh->engine_done || sh->pending.has_value(); });
    if (sh->heartbeats_over || sh->engine_done) return;
    const PendingCheckpoint p = std::move(*sh->pending);
    sh->pending.reset();
    lock.unlock();
    const Reply r = upload_checkpoint(client, job, p);
    lock.lock();
    if (r.ok() && r.body.is_object() && r.body.value("stored", false)) {
      log.info("checkpoint of job " + job.id + " uploaded (" + p.position + ", " + std::to_string(p.bytes.size()) +
               " bytes)");
      failures = 0;
    } else if (r.ok()) {
      // Not stored: the job is no longer this attempt's; the heartbeat says so too.
      log.info("checkpoint of job " + job.id + " not stored (" + r.body.value("reason", std::string("?")) + ")");
    } else if (failures++ == 0) {
      log.error("checkpoint upload of job " + job.id + " failed (" + r.describe() + "); running on");
    }
  }
}

// The last checkpoint before the job is released: a few tries, as it is what the next attempt
// starts from.
void upload_final(const ClaimedJob& job, const Connection& connection, const PendingCheckpoint& p, const Log& log) {
  ServerClient client(connection, kCheckpointTimeouts);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const Reply r = upload_checkpoint(client, job, p);
    if (r.ok()) {
      const bool stored = r.body.is_object() && r.body.value("stored", false);
      log.info("last checkpoint of job " + job.id + (stored ? " uploaded (" : " not stored (") + p.position + ")");
      return;
    }
    if (!r.transient() || attempt == 3) {
      log.error("last checkpoint of job " + job.id + " not uploaded (" + r.describe() + ")");
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300 * attempt));
  }
}

}  // namespace

JobOutcome run_job(const ClaimedJob& job, const Connection& connection, const std::string& host,
                   const Log& log, const RunSettings& settings) {
  ProtocolParams params;
  try {
    params = json::protocol_params_from_json(job.params);
    validate(params);
  } catch (...) {
    return failure_of(std::current_exception());
  }

  auto sh = std::make_shared<Shared>();
  sh->progress.cycles_total = params.transient_cycles + params.measured_cycles;
  const bool checkpoints = settings.checkpoint_every_s > 0;
  std::shared_ptr<const ProtocolCheckpoint> resume;
  if (job.checkpoint.is_object()) resume = fetch_checkpoint(job, connection, params, sh->progress, log);
  std::thread engine, heartbeats, uploads;
  {
    const StopSignalsBlocked blocked;  // the signals stay with this thread
    engine = std::thread(run_engine, sh, params, host, resume, settings.checkpoint_every_s, checkpoints,
                         settings.threads, settings.test_hooks);
    heartbeats = std::thread(send_heartbeats, sh, job, connection, log);
    if (checkpoints) uploads = std::thread(send_checkpoints, sh, job, connection, log);
  }
  const auto join_or_detach = [](std::thread& t, bool join) {
    if (!t.joinable()) return;
    join ? t.join() : t.detach();
  };

  std::unique_lock lock(sh->m);
  while (!sh->engine_done) {
    if (stop_requested()) {
      // With checkpoints, a last one first, at the engine's next safe point (waited for a few
      // seconds at most): the next attempt goes on from there.
      if (checkpoints && !sh->abandoned && !sh->final_requested) {
        sh->final_requested = true;
        sh->cv.wait_for(lock, kFinalCheckpointWait, [&] { return sh->engine_done; });
        if (sh->engine_done && sh->outcome.kind != JobOutcome::Kind::handed_off) break;  // it finished: report it
        if (sh->engine_done && sh->final_checkpoint) {
          const PendingCheckpoint p = *sh->final_checkpoint;
          lock.unlock();
          upload_final(job, connection, p, log);
          lock.lock();
        }
      }
      // Not waiting for the engine: it looks at the stop flag only between phases' chunks
      // (seconds apart for large N), and whoever sent the signal wants us gone now.
      sh->stop = true;
      sh->heartbeats_over = true;
      JobOutcome out;
      out.kind = sh->abandoned ? JobOutcome::Kind::abandoned : JobOutcome::Kind::interrupted;
      out.reason = sh->reason;
      const bool done = sh->engine_done;
      out.engine_still_running = !done;
      lock.unlock();
      sh->cv.notify_all();
      join_or_detach(engine, done);
      heartbeats.detach();
      if (uploads.joinable()) uploads.detach();
      return out;
    }
    if (checkpoints && settings.hand_off_at && !sh->final_requested &&
        std::chrono::steady_clock::now() >= *settings.hand_off_at) {
      sh->final_requested = true;
      log.info("job " + job.id + ": the time budget ends soon; checkpointing it to hand it on");
    }
    sh->cv.wait_for(lock, kWatchInterval);
  }
  sh->heartbeats_over = true;
  JobOutcome out = std::move(sh->outcome);
  if (out.kind == JobOutcome::Kind::abandoned) out.reason = sh->reason;
  const std::optional<PendingCheckpoint> last = std::move(sh->final_checkpoint);
  lock.unlock();
  sh->cv.notify_all();
  engine.join();
  heartbeats.join();
  join_or_detach(uploads, true);
  if (out.kind == JobOutcome::Kind::handed_off) {
    if (last) upload_final(job, connection, *last, log);
  }
  return out;
}

}  // namespace dilatancy::worker
