// dilatancy-worker: claims jobs from a dilatancy-server, runs them, reports back, loops
// (server/API.md, "Processes" and "Worker routes").
#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "backoff.hpp"
#include "delivery.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/version.hpp"
#include "host_name.hpp"
#include "job_runner.hpp"
#include "log.hpp"
#include "options.hpp"
#include "server_client.hpp"
#include "stop_signal.hpp"

namespace dilatancy::worker {

namespace {

constexpr int kGoOn = -1;  // from handle_job: claim the next job
constexpr Timeouts kReleaseTimeouts{1, 2};  // one try on the way out; nobody waits long

// For the exits that leave the engine thread running: returning from main would destroy
// statics under its feet, and there is nothing left worth flushing but stdio.
[[noreturn]] void exit_now(int code) {
  std::fflush(nullptr);
  std::_Exit(code);
}

// One try, short timeouts: when the server itself died (PDEATHSIG) the connection is refused
// at once and the worker is gone well under a second after the signal.
void release(const Connection& connection, const ClaimedJob& job, const Log& log) {
  ServerClient quick(connection, kReleaseTimeouts);
  const Reply r = quick.post_job(job, "release", nlohmann::json::object());
  if (r.ok()) {
    log.info("released job " + job.id);
  } else {
    log.info("release of job " + job.id + " failed (" + r.describe() + "); its lease will run out");
  }
}

std::string error_text(const nlohmann::json& error) {
  return error.is_object() && error.contains("error") && error["error"].is_string()
             ? error["error"].get<std::string>()
             : error.dump();
}

class Worker {
 public:
  explicit Worker(const Options& opt)
      : opt_(opt),
        log_(opt.id, opt.quiet),
        connection_{opt.server, opt.token, opt.id},
        client_(connection_),
        host_(host_name()),
        version_(build_info().version) {}

  int run() {
    log_.info("started: engine " + version_ + ", server " + opt_.server +
              (opt_.slurm_job.empty() ? "" : ", Slurm job " + opt_.slurm_job) +
              (opt_.time_budget_s > 0 ? ", time budget " + format_seconds(opt_.time_budget_s) + " s" : ""));
    Backoff backoff(first_backoff(), opt_.max_backoff_s);  // with jitter: backoff.hpp
    while (!stop_requested()) {
      std::optional<double> remaining;
      if (opt_.time_budget_s > 0) {
        remaining = opt_.time_budget_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
        if (*remaining <= 0) {
          log_.info("time budget spent; exiting");
          return 0;
        }
      }
      const Reply r = client_.claim(host_, version_, remaining, opt_.slurm_job, opt_.checkpoint_every_s > 0);
      if (r.status == 204) {
        backoff.reset();
        if (opt_.exit_when_idle) {
          log_.info(remaining ? "no job that fits in the " + format_seconds(*remaining) + " s left; exiting (--exit-when-idle)"
                              : std::string("no job; exiting (--exit-when-idle)"));
          return 0;
        }
        sleep_unless_stopped(opt_.poll_s);
        continue;
      }
      if (r.transient()) {
        const double wait = backoff.next();
        log_.info("claim failed (" + r.describe() + "); retry in " + format_seconds(wait) + " s");
        sleep_unless_stopped(wait);
        continue;
      }
      if (r.status == 409) {
        log_.error("the server refuses this worker: " + r.describe());
        return 1;
      }
      if (r.status == 401) {
        log_.error("the server rejects the token: " + r.describe());
        return 1;
      }
      if (r.status != 200) {
        log_.error("claim refused (" + r.describe() + ")");
        return 1;
      }
      std::string problem;
      const auto job = parse_claim(r.body, problem);
      if (!job) {
        // A server bug; the job (if one was handed out) goes back when its lease runs out.
        const double wait = backoff.next();
        log_.error("claim answer unusable: " + problem + "; retry in " + format_seconds(wait) + " s");
        sleep_unless_stopped(wait);
        continue;
      }
      backoff.reset();
      if (stop_requested()) {  // the signal came while the claim was in flight
        release(connection_, *job, log_);
        break;
      }
      if (const int code = handle_job(*job); code != kGoOn) return code;
    }
    log_.info(std::string("stopping on ") + stop_signal_name());
    return 0;
  }

 private:
  double first_backoff() const { return std::min(0.5, opt_.max_backoff_s); }

  // Runs the job and reports on it. Returns an exit code, or kGoOn.
  int handle_job(const ClaimedJob& job) {
    log_.info("claimed job " + job.id + " (attempt " + job.attempt.dump() + ")" +
              (job.checkpoint.is_object() ? ", with a checkpoint at " + job.checkpoint.value("position", std::string("?"))
                                          : std::string()));
    RunSettings settings;
    settings.checkpoint_every_s = opt_.checkpoint_every_s;
    settings.threads = opt_.threads;
    settings.test_hooks = opt_.test_hooks;
    if (opt_.time_budget_s > 0 && opt_.checkpoint_every_s > 0) {
      // Time to reach a safe point, write, upload and release: a twentieth, 1 s to 30 s.
      const double margin = std::clamp(0.05 * opt_.time_budget_s, 1.0, 30.0);
      settings.hand_off_at = started_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                            std::chrono::duration<double>(opt_.time_budget_s - margin));
    }
    JobOutcome out = run_job(job, connection_, host_, log_, settings);
    switch (out.kind) {
      case JobOutcome::Kind::handed_off:
        log_.info("time budget nearly spent: job " + job.id + " checkpointed; releasing it");
        release(connection_, job, log_);
        return kGoOn;
      case JobOutcome::Kind::interrupted:
        log_.info(std::string(stop_signal_name()) + " while job " + job.id + " ran; releasing it");
        release(connection_, job, log_);
        exit_now(0);
      case JobOutcome::Kind::abandoned:
        // No release: the job is no longer this worker's attempt.
        if (out.engine_still_running) {  // the stop came while the engine wound down
          log_.info(std::string("stopping on ") + stop_signal_name());
          exit_now(0);
        }
        return kGoOn;
      case JobOutcome::Kind::done: {
        log_.info("done job " + job.id + " in " + format_seconds(out.wall_time_s) + " s");
        if (!opt_.slurm_job.empty()) out.provenance["slurm_job"] = opt_.slurm_job;  // which pilot computed it
        const nlohmann::json fields = {{"result", std::move(out.result)},
                                       {"provenance", std::move(out.provenance)},
                                       {"snapshot", std::move(out.snapshot)}};
        return report(job, "result", fields);
      }
      case JobOutcome::Kind::failed: {
        log_.error("job " + job.id + " failed: " + error_text(out.error) +
                   (out.retryable ? " (retryable)" : " (not retryable)"));
        const nlohmann::json fields = {{"error", std::move(out.error)}, {"retryable", out.retryable}};
        return report(job, "failure", fields);
      }
    }
    return kGoOn;
  }

  int report(const ClaimedJob& job, const char* route, const nlohmann::json& fields) {
    // delivered, dropped (logged) and abandoned (a stop: the loop then exits 0) all go on.
    return deliver(client_, job, route, fields, opt_.max_backoff_s, log_) == Delivery::unauthorized ? 1 : kGoOn;
  }

  const Options& opt_;
  const Log log_;
  const Connection connection_;
  ServerClient client_;
  const std::string host_;
  const std::string version_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace

}  // namespace dilatancy::worker

int main(int argc, char** argv) {
  namespace w = dilatancy::worker;
  w::Options opt;
  try {
    opt = w::parse_options(argc, argv, std::getenv("DILATANCY_TOKEN"),
                           w::host_name() + "-" + std::to_string(getpid()));
  } catch (const w::UsageError& e) {
    std::fprintf(stderr, "dilatancy-worker: %s\n", e.what());
    return 2;
  }
  opt.slurm_job = w::slurm_job_from_environment();
  try {
    opt.test_hooks = dilatancy::test_hooks_from_environment();  // tests only: DILATANCY_TEST_*
  } catch (const dilatancy::InvalidParameter& e) {
    std::fprintf(stderr, "dilatancy-worker: %s\n", e.what());
    return 2;
  }
  if (opt.help) {
    std::fputs(opt.help_text.c_str(), stdout);
    return 0;
  }
  if (opt.version) {
    const auto& b = dilatancy::build_info();
    std::printf("dilatancy-worker %s (git %s, %s)\n", b.version.c_str(), b.git_commit.c_str(),
                b.build_type.c_str());
    return 0;
  }
  w::install_stop_handlers();
  return w::Worker(opt).run();
}
