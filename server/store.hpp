#pragma once
// The store owns every SQL statement of the service: the queue, the results and their
// provenance, in one SQLite file (WAL, synchronous=FULL: a committed result survives a killed
// process and a power cut). One connection, serialised by a mutex: SQLite has a single writer
// anyway, and every method is one short transaction, so claims are atomic by construction.
// It answers in typed records (job_record.hpp, sweep_record.hpp, result_record.hpp, and the
// structs below), never in JSON: the JSON texts it keeps (parameters, progress, results) it
// hands back as text.
#include <array>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "group_commit.hpp"
#include "job_record.hpp"
#include "job_state.hpp"
#include "study_row.hpp"
#include "refinement_record.hpp"
#include "result_record.hpp"
#include "sqlite.hpp"
#include "sweep_record.hpp"

namespace dilatancy::service {

using Id = std::int64_t;

struct NewJob {
  std::string identity;     // engine version + canonical parameters
  std::string params_json;  // canonical parameters (every ParamSpec key)
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  double estimated_s = 0;   // dilatancy::estimate_cost(params).seconds
};

// One point of a study a job serves (study_spec.hpp): `job` indexes the sweep's jobs.
struct StudyTag {
  std::size_t job = 0;
  int reference = 0;
  std::string knob;             // a knob, or "preset"
  std::optional<double> value;  // the knob's value; none for a preset
  std::string preset;           // the preset's name for knob "preset"
};

struct SweepCreated {
  Id id = 0;
  int jobs = 0, reused = 0;
};

struct Claim {
  Id job_id = 0, sweep_id = 0;
  int attempt = 0;
  std::string params_json;
  std::string identity;
};

// Who asks for a job, and what it can take.
struct ClaimRequest {
  std::string worker_id, host;
  std::optional<std::string> slurm_job;     // the pilot's Slurm job ("12345_7")
  std::optional<double> max_estimated_s;    // only jobs estimated to take no longer than this
};

struct ExportCreated {
  Id id = 0;
  double lease_expires = 0;
  std::vector<Claim> jobs;
};

// A worker's hold on a job: the job, the worker and the attempt it was given.
struct Hold {
  Id job_id = 0;
  std::string worker_id;
  int attempt = 0;
};


struct ResultFilter {
  std::optional<double> pressure, mu, gamma, gamma_min, gamma_max;
  std::optional<Id> sweep;
  // Any other engine parameter (a ParamSpec key), within a relative 1e-9 as above.
  struct Param {
    std::string key;
    double value;
  };
  std::vector<Param> params;
  std::optional<std::string> preset;  // the sweep's preset ("standard" when it named none)
  // Provenance, exact: engine_version, git_commit, build_type, host, worker_id.
  std::vector<std::pair<std::string, std::string>> provenance;
};
// The provenance columns a ResultFilter may name.
inline constexpr std::array<const char*, 5> kProvenanceKeys = {"engine_version", "git_commit", "build_type", "host",
                                                                "worker_id"};

// The worker id under which an export holds its jobs.
std::string export_worker_id(Id export_id);

enum class HoldState { current, cancelled, lost };

// The latest checkpoint a worker uploaded for a job (issue 16; migration 005).
struct CheckpointRow {
  int attempt = 0;
  std::string worker_id, engine_version;
  std::int64_t step = 0;
  std::string phase, position;  // "shear", "shear, cycle 3.5 of 20, step 123456"
  std::optional<double> fraction;
  std::int64_t bytes = 0;
  std::string data;  // the checkpoint file; empty when read without it
  double created_at = 0;
};

struct JobChange {  // what changed, for the event stream
  Id job_id = 0, sweep_id = 0;
};

class Store {
 public:
  explicit Store(const std::string& path);  // opens, sets WAL, applies pending migrations

  int schema_version();

  // estimated_job_s: the expected seconds per job (the ETA's figure until the sweep's own
  // jobs give one; 0: none); study: the points a study's jobs serve.
  SweepCreated create_sweep(const std::string& name, int priority, const std::string& spec_json,
                            const std::vector<NewJob>& jobs, int max_attempts, double now,
                            double estimated_job_s = 0, bool estimate_measured = false,
                            const std::vector<StudyTag>& study = {}, const std::string& description = "",
                            const std::string& tags_json = "[]",
                            const RefinementRoundRecord* first_round = nullptr);
  // A sweep's study points in (reference, knob, value, preset, seed) order; empty when the
  // sweep is no study.
  std::vector<StudyRow> study_rows(Id sweep);
  std::vector<Id> sweep_ids(const std::optional<std::string>& tag = std::nullopt);  // newest first
  // A sweep's description and tags (a JSON array text); each left as it is when not given.
  // False when there is no such sweep.
  bool set_notes(Id id, const std::optional<std::string>& description, const std::optional<std::string>& tags_json);
  // The sweep's row and its jobs' tally (running_s_per_job measured at `now`).
  std::optional<SweepRecord> sweep(Id id, double now);
  // What the ETA rules need of the work a sweep has left (sweep_eta); workers are those seen
  // within lease_s before now.
  EtaFacts eta_facts(Id id, double now, double lease_s);
  int cancel_sweep(Id id, double now);
  int retry_sweep(Id id);
  bool set_priority(Id id, int priority);

  std::optional<JobWithResult> job(Id id);
  JobPage sweep_jobs(Id sweep, const std::optional<JobState>& state, int limit, int offset);

  std::optional<Claim> claim(const ClaimRequest& request, double lease_s, double now);
  // Leases up to `limit` queued jobs (of one sweep, or any) to a new export under the worker
  // id export_worker_id(id), all in one transaction: the claim of many at once.
  ExportCreated export_jobs(int limit, std::optional<Id> sweep, double lease_s, double now);
  // Jobs created before estimated_s existed: (id, params JSON); and filling one in.
  std::vector<std::pair<Id, std::string>> jobs_without_estimate();
  void set_estimate(Id job_id, double estimated_s);
  // Extends the lease when the hold is current; otherwise says why not.
  HoldState heartbeat(const Hold& h, const std::string& progress_json, double lease_s,
                      double now, Id* sweep_id);
  // Stores the result once per identity and marks every job waiting on it done. Returns the
  // jobs that changed; `duplicate` tells whether the identity already had a result. Results
  // arriving together share a transaction and its fsync (group_commit.hpp); each returns once
  // its commit is durable, and one that fails (its own SQL error) fails alone.
  std::vector<JobChange> store_result(Id job_id, const ResultRecord& row, double now,
                                      bool* duplicate, bool* found);
  // A failed attempt: final (not retryable, or out of attempts) or back to the queue.
  std::optional<JobChange> fail(const Hold& h, const std::string& error, bool retryable,
                                double now);
  // An offline batch's results and failures (offline.cpp), all in one transaction: when any
  // of it cannot be stored (a full disk), none of it is. Counted as store_result and fail do.
  struct ImportedResult {
    Id job = 0;
    ResultRecord row;
  };
  struct ImportedFailure {
    Hold hold;
    std::string error;
    bool retryable = false;
  };
  struct ImportOutcome {
    int stored = 0, duplicates = 0, failed = 0, ignored = 0;
    std::vector<JobChange> changed;
  };
  ImportOutcome import_batch(const std::vector<ImportedResult>& results,
                             const std::vector<ImportedFailure>& failures, double now);
  std::optional<JobChange> release(const Hold& h);
  // Running jobs whose lease ended: back to the queue, or failed after max_attempts.
  std::vector<JobChange> expire_leases(double now);

  // Rows in (pressure, mu, gamma, seed, job) order.
  ResultPage results(const ResultFilter& f, int limit, int offset);
  void for_each_result(const ResultFilter& f, const std::function<void(const ResultRecord&)>& row);
  // The same rows, each with the canonical parameters of its job (jobs.params, a JSON object
  // text: every engine parameter, the seed included), for GET /api/results/aggregate.
  void for_each_result_with_params(const ResultFilter& f,
                                   const std::function<void(const ResultRecord&, const std::string& params_json)>& row);
  // And with where each came from, for the CSV.
  void for_each_result_with_provenance(
      const ResultFilter& f,
      const std::function<void(const ResultRecord&, const std::string& params_json, const ResultOrigin&)>& row);

  // The snapshot of the result a job is linked to; nullopt when it has none.
  std::optional<std::string> snapshot(Id job_id);

  int active_workers(double now, double window);
  // Which of these identities already have a stored result (a campaign's dry run).
  std::vector<bool> stored(const std::vector<std::string>& identities);
  // What a sweep's done jobs cost: distinct results, Σ CPU and wall seconds of computing them.
  struct SweepCost {
    int results = 0;
    double cpu_s = 0, wall_s = 0;
  };
  SweepCost sweep_cost(Id sweep);
  // Σ CPU seconds over Σ estimated seconds of the last `window` results computed here that
  // carry both (how this server's machines compare with the cost model), and how many.
  struct CostRatio {
    int results = 0;
    double ratio = 1;
  };
  CostRatio recent_cost_ratio(int window);
  // Whether the result a job is linked to kept its final snapshot.
  bool has_snapshot(Id job_id);
  bool job_exists(Id id);
  bool sweep_exists(Id id);
  std::optional<JobEventRecord> job_event(Id id);
  // The identity and current hold of a job, for checking an imported result against it.
  struct JobIdentity {
    std::string identity;
    double pressure = 0, gamma = 0, mu = 0;
    std::int64_t seed = 0;
  };
  std::optional<JobIdentity> job_identity(Id id);

  // Adaptive sweeps (issue 18; store_refinement.cpp). add_round writes a planned round, its
  // decisions and its jobs in one transaction, and only when `round.round` is the next round of
  // the sweep and none of its jobs is queued or running: -1 when not (a round planned twice,
  // by two threads or across a restart, lands once), else the jobs it added.
  RefinementFacts refinement_facts(Id sweep);
  std::optional<RefinementRoundRecord> last_round(Id sweep);  // without decisions
  int add_round(Id sweep, const RefinementRoundRecord& round, const std::vector<NewJob>& jobs, int max_attempts,
                double now);
  std::vector<RefinementRoundRecord> refinement_rounds(Id sweep);  // with decisions, in order
  std::vector<Id> refining_sweeps();  // those whose latest round is a batch
  int unfinished_jobs(Id sweep);      // queued or running
  // CPU seconds of the results the sweep's own jobs computed (wall where a result has no CPU).
  double spent_cpu_s(Id sweep);

  // Checkpoints (issue 16). put_checkpoint replaces the job's checkpoint when `h` is its
  // current hold (state running, this worker and attempt), else writes nothing.
  HoldState put_checkpoint(const Hold& h, const CheckpointRow& row, Id* sweep_id);
  std::optional<CheckpointRow> checkpoint(Id job_id, bool with_data);
  std::optional<std::string> job_params(Id job_id);  // the job's params JSON
  int prune_checkpoints();  // drops those of jobs no longer queued or running; how many

 private:
  // Inserts a sweep's jobs, each linked to a stored result of its identity when there is one
  // (reused, done); a job whose identity the sweep has already is skipped. Lock held, inside
  // the caller's transaction. Returns {jobs inserted, reused}; their ids in `ids` when given.
  std::pair<int, int> insert_jobs_in(Id sweep, int priority, const std::vector<NewJob>& jobs, int max_attempts,
                                     double now, std::vector<Id>* ids);
  void insert_round_in(Id sweep, const RefinementRoundRecord& round, int jobs);
  // store_result and fail with the lock held, inside the caller's transaction.
  std::vector<JobChange> store_result_in(Id job_id, const ResultRecord& row, double now, bool* duplicate,
                                         bool* found);
  std::optional<JobChange> fail_in(const Hold& h, const std::string& error, bool retryable, double now);
  // recent_cost_ratio with the lock held, over `measured` (r.cpu_time_s or r.wall_time_s).
  CostRatio recent_ratio(const char* measured, int window);
  // At open: a column for each measured field of dilatancy/result_fields.hpp the results table lacks.
  void add_result_columns();

  // A result waiting for its group's commit.
  struct PendingResult {
    Id job_id = 0;
    const ResultRecord* row = nullptr;
    double now = 0;
    bool duplicate = false, found = false;
    std::vector<JobChange> changed;
    std::exception_ptr error;  // its own failure; the others of its batch are stored
  };
  void commit_results(const std::vector<PendingResult*>& batch);

  std::mutex mutex_;
  sql::Connection db_;
  GroupCommit<PendingResult> result_commits_{[this](const std::vector<PendingResult*>& b) { commit_results(b); }};
};

}  // namespace dilatancy::service
