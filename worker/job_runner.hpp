#pragma once
// Running one claimed job: the engine on its own thread, a heartbeat thread that reports the
// latest progress every heartbeat_s and learns from the answer whether to go on, and the
// calling thread watching both and the stop signal.
#include <chrono>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "dilatancy/test_hooks.hpp"

#include "log.hpp"
#include "server_client.hpp"

namespace dilatancy::worker {

struct JobOutcome {
  enum class Kind {
    done,         // `result` and `provenance` are ready to deliver
    failed,       // `error` (dilatancy::json::error_json) and `retryable` are ready to report
    abandoned,    // the server said stop (cancelled, lease lost): nothing to report
    interrupted,  // SIGTERM/SIGINT while the engine ran: the caller releases the job and exits
    handed_off,   // stopped at `RunSettings::hand_off_at` after a checkpoint: the caller releases
  };
  Kind kind = Kind::failed;
  nlohmann::json result, provenance, error;
  nlohmann::json snapshot;  // done: the final configuration (dump_json), for the page's picture
  bool retryable = false;
  std::string reason;      // abandoned: the server's reason
  double wall_time_s = 0;  // done and failed: the engine's run
  // The engine thread is still running (interrupted, or a stop while waiting for an abandoned
  // run to notice): the process must end with std::_Exit, not by returning from main.
  bool engine_still_running = false;
};

// Checkpoints (issue 16; API.md "Checkpoints").
struct RunSettings {
  double checkpoint_every_s = 0;  // upload one this often while the job runs; 0: never
  int threads = 1;  // the engine's threads for the job (RunControl::threads)
  // Checkpoint and stop there (a pilot's time running out): the outcome is handed_off.
  std::optional<std::chrono::steady_clock::time_point> hand_off_at;
  TestHooks test_hooks;  // tests only (dilatancy/test_hooks.hpp)
};

// Parses and validates the job's params (dilatancy::json::protocol_params_from_json and
// dilatancy::validate; an error there is a non-retryable failure), then runs the protocol.
// Returns when the engine is done, when it has stopped after the server said stop, or on a stop
// request: at once without checkpoints, else after a last checkpoint is uploaded (waiting for the
// engine's next safe point at most kFinalCheckpointWait).
// A job claimed with a checkpoint goes on from it: fetched, decoded and checked against the
// job's parameters; refused (its reason in the log and in the progress as "resume_refused"),
// the job starts from zero. The progress of a resumed attempt carries "resumed_from".
JobOutcome run_job(const ClaimedJob& job, const Connection& connection, const std::string& host,
                   const Log& log, const RunSettings& settings = {});

// Short: the server gives its local workers 5 s after SIGTERM before SIGKILL.
inline constexpr std::chrono::seconds kFinalCheckpointWait{3};

}  // namespace dilatancy::worker
