#pragma once
// The service layer between the routes and the store: request bodies in, response bodies out,
// the rules of the queue (leases, attempts, reuse of results) and the change events. The store
// answers in records; their JSON is records_json.hpp's, a sweep's state and ETA
// sweep_status.hpp's. Errors: InvalidParameter (400, its field) and ApiError (its status).
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "events.hpp"
#include "job_state.hpp"
#include "store.hpp"
#include "sweep_events.hpp"
#include "sweep_spec.hpp"
#include "sweep_status.hpp"

namespace dilatancy::service {

using Json = nlohmann::json;

struct ServiceConfig {
  double lease_s = 30;
  int max_attempts = 3;
  int local_workers = 0;
};

// What POST /api/slurm/pilots gives the pilots: known once the server is bound.
struct PilotDefaults {
  std::string public_url;  // the server as compute nodes reach it (--public-url)
  std::string token;       // written to dir/token (0600) for the pilots to read
  std::string dir;         // batch scripts and pilot logs (beside the database)
  std::string worker_bin;
};

// A pilot claims only a job whose estimated seconds, times this factor plus this margin, fit in
// what it has left: the estimate is for the reference machine, and nodes differ.
inline constexpr double kPilotSafetyFactor = 1.5;
inline constexpr double kPilotMarginS = 10;
// The cost model is calibrated on one machine: once this server has computed this many
// results (of its last kCalibrationResults), estimates are scaled by their CPU time over estimate.
inline constexpr int kCalibrationResults = 50;
inline constexpr int kMinCalibrationResults = 3;

// A worker that checkpoints (claim "checkpoints": true) hands a job on before its time ends,
// so it may take one that does not fit; not with less than this left.
inline constexpr double kCheckpointingMinS = 2;
// The largest checkpoint kept (decoded): N = 10⁶ disks come to about 170 MB, beyond the body
// limit of worker routes; a paper job (N = 4000) to about 1 MB.
inline constexpr std::size_t kMaxCheckpointBytes = std::size_t{46} << 20;

class Service {
 public:
  Service(Store& store, EventHub& events, ServiceConfig config);

  Json health();
  Json presets();

  Json submit_sweep(const Json& body);  // {"id", "jobs", "reused", "url"}
  Json sweeps(const std::optional<std::string>& tag = std::nullopt);  // newest first; ?tag= filters
  Json sweep(Id id);
  Json cancel_sweep(Id id);
  Json retry_sweep(Id id);
  Json update_sweep(Id id, const Json& body);
  Json sweep_jobs(Id id, const std::optional<JobState>& state, int limit, int offset);
  Json job(Id id);
  Json study(Id id);              // a study sweep's analysis (study_analysis.hpp); 404 for others
  std::string study_csv(Id id);   // its points as CSV

  // Campaigns (API.md "Campaigns", campaigns.cpp): "reproduce the paper" as one request.
  // submit_campaign sets *created to whether it wrote anything (a dry run writes nothing).
  Json submit_campaign(const Json& body, bool* created);
  Json campaigns();
  Json campaign(Id id);         // the sweep summary; 404 for a sweep that is no campaign
  // The claims checked on its stored results, and its figures' data. phi0: "relaxed" (φ0 at
  // the end of the relaxation under P, the engine's) or "unsheared" (φ0 as the same packing,
  // same seed, runs the same cycles without shear: δφ less the γ0,eff = 0 control's δφ).
  Json campaign_report(Id id, const std::string& phi0 = "relaxed");

  // Adaptive sweeps (refinements.cpp, issue 18): a sweep or campaign with a "goal" is refined
  // round by round; its rounds, decisions and the located γ_c and δφ_max of each curve.
  Json refinement(Id id);  // 404 for a sweep without a goal
  // Plans the sweep's next rounds when none of its jobs is left (idempotent: a round lands once).
  void refine(Id sweep);
  // Every refining sweep (at start, and periodically: a round a crash or a missed trigger left).
  void resume_refinements();

  Json results(const ResultFilter& f, int limit, int offset);
  std::string results_csv(const ResultFilter& f);
  Json aggregate_results(const ResultFilter& f);  // grouped over seeds (API.md)
  std::string snapshot(Id job);                    // JSON text, 404 when there is none

  // Worker routes. claim: nullopt when the queue is empty.
  std::optional<Json> claim(const Json& body);
  Json heartbeat(Id job, const Json& body);
  Json report_result(Id job, const Json& body);
  Json report_failure(Id job, const Json& body);
  Json release(Id job, const Json& body);
  // Checkpoints (issue 16; API.md "Checkpoints"): the latest one per job, decoded and checked
  // against the job's parameters and the engine version before it is kept; the next claim of
  // a requeued job names it, and the worker fetches it (404 when there is none).
  Json upload_checkpoint(Id job, const Json& body);
  std::string checkpoint_file(Id job);

  void expire_leases();  // called periodically

  // Offline mode (API.md, "Offline batches"): queued jobs leased to a file, results imported.
  Json export_jobs(const Json& body);
  Json import_results(const Json& body);

  // Pilots under Slurm (API.md, "Slurm pilots").
  void set_pilot_defaults(PilotDefaults d) { pilots_ = std::move(d); }
  Json submit_pilots(const Json& body);
  Json pilots(const std::string& array_job_id);
  Json cancel_pilots(const std::string& array_job_id);

  // Jobs created before migration 003 get their estimated seconds (called once at start).
  int fill_in_estimates();

  const ServiceConfig& config() const { return config_; }

 private:
  std::optional<SweepSummary> summary(Id id, double now);
  void publish_changes(Id job_id, Id sweep_id);
  void publish_sweep(Id sweep_id);      // marks it: its event follows within kSweepEventPeriod
  void publish_sweep_now(Id sweep_id);  // computes and publishes it (sweep_events_'s thread)
  // Refinement: round 0 of a sweep with a goal, the budget it must fit, the status a summary
  // shows, and the rounds to plan once jobs of these sweeps ended (errors logged, not thrown).
  static RefinementRoundRecord initial_round(const SweepSpec& spec, double now);
  void check_goal_budget(const SweepSpec& spec);
  double estimate_scale();  // the calibration above, 1 until there are enough results
  std::optional<RefinementStatus> refinement_status(Id sweep, const std::string& spec_json);
  void refine_after(const std::vector<Id>& sweeps);
  bool has_goal(Id sweep);  // remembered per sweep: a sweep's goal never changes
  // GET /api/sweeps/{id}/refinement's curves, recomputed only when the sweep's counts changed.
  Json refinement_curves(Id id, const JobCounts& counts, const Goal& goal);

  Store& store_;
  EventHub& events_;
  ServiceConfig config_;
  PilotDefaults pilots_;
  std::mutex refine_mutex_;  // one planner at a time (the store keeps a round from landing twice anyway)
  struct CachedCurves {
    JobCounts counts;
    Json curves;
  };
  std::mutex goal_mutex_;
  std::map<Id, bool> has_goal_;
  std::mutex curves_mutex_;
  std::map<Id, CachedCurves> curves_;
  SweepEvents sweep_events_;  // last: its thread stops first, before what it reads goes
};

double now_seconds();  // Unix time

}  // namespace dilatancy::service
