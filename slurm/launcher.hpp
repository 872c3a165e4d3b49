#pragma once
// Pilot workers under Slurm (docs/clusters.md, "Clusters"): one `sbatch --array=1-K%M` of identical
// dilatancy-worker pilots pointed at the server, each claiming jobs until its time runs low;
// their states from scontrol; scancel. Shared by the dilatancy-slurm program and the server's
// /api/slurm routes. Programs run with an argument vector, never through a shell; every string
// that reaches the batch script or sbatch's command line is validated first, and an error is a
// dilatancy::InvalidParameter naming the field (the JSON key; the CLI flag is --KEY with '-').
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dilatancy::slurm {

struct PilotSpec {
  int pilots = 1;                    // K: array tasks
  std::optional<int> concurrent;     // M: at most this many at once (%M); default K
  std::string time_limit;            // Slurm's forms: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S
  int cpus_per_task = 1;
  std::optional<std::string> partition, account;
  std::string server;                // http://HOST:PORT, as the compute nodes reach it
  std::optional<std::string> token_file;  // read by each pilot; 0600, on a shared filesystem
  std::string worker_bin;            // absolute path of dilatancy-worker, same on every node
  std::string dir;                   // absolute: the batch script and the pilots' logs
};

inline constexpr int kMaxPilots = 10000;
inline constexpr int kMaxCpusPerTask = 1024;
inline constexpr double kMinTimeLimitS = 60;
inline constexpr double kMaxTimeLimitS = 365.0 * 86400;

// Throws InvalidParameter(field, ...) for the first bad field.
void validate(const PilotSpec& spec);
// Slurm's time forms, in seconds; InvalidParameter("time_limit") when malformed or out of range.
double parse_time_limit(const std::string& text);
// What a pilot keeps back from its time limit to finish its last report and exit.
double pilot_reserve_s(double time_limit_s);

std::string batch_script(const PilotSpec& spec);
// The sbatch argument vector for a script at `script_path`.
std::vector<std::string> sbatch_argv(const PilotSpec& spec, const std::string& script_path);

// A failure of sbatch, scontrol or scancel (not installed, refused, timed out), with its stderr.
class SlurmError : public std::runtime_error {
 public:
  SlurmError(const std::string& message, bool unknown_job = false)
      : std::runtime_error(message), unknown_job_(unknown_job) {}
  bool unknown_job() const { return unknown_job_; }  // scontrol/scancel: no such job

 private:
  bool unknown_job_;
};

struct Submitted {
  std::string array_job_id;  // "12345"
  std::string script_path;
};

// Validates, writes the script into spec.dir (0700) and runs sbatch. Throws SlurmError.
Submitted submit(const PilotSpec& spec);

struct PilotState {
  std::string job_id;     // "12345_3", or "12345_[4-8%2]" for tasks still pending as one record
  std::string state;      // PENDING, RUNNING, COMPLETED, CANCELLED, TIMEOUT, FAILED, ...
  std::string node;       // where it runs or ran; "" while pending
  std::string run_time;   // as Slurm prints it
  std::string reason;     // why it waits, or None
};

// `id` must be digits (an array job id); InvalidParameter("id") otherwise.
void check_job_id(const std::string& id);
// The array's tasks from `scontrol -o show job ID` (finished tasks stay visible for
// slurmctld's MinJobAge, 300 s by default). Throws SlurmError (unknown_job when Slurm has none).
std::vector<PilotState> status(const std::string& array_job_id);
// Parses scontrol's one-line records; exposed for tests.
std::vector<PilotState> parse_scontrol(const std::string& text);
// scancel ID: pending tasks go, running ones get SIGTERM (and release their job).
void cancel(const std::string& array_job_id);

}  // namespace dilatancy::slurm
