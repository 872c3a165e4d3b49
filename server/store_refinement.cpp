// The Store's SQL for adaptive sweeps (issue 18, migration 007): the facts a round is planned
// from, and the round written with its decisions and jobs in one transaction.
#include <cmath>

#include "store.hpp"
#include "store_sql.hpp"

namespace dilatancy::service {

namespace {

constexpr const char* kRoundColumns =
    "round, planned_at, jobs, estimated_cpu_s, spent_cpu_s, outcome, reason FROM refinement_rounds";

RefinementRoundRecord round_at(const sql::Statement& st) {
  RefinementRoundRecord r;
  r.round = static_cast<int>(st.integer(0));
  r.planned_at = st.real(1);
  r.jobs = static_cast<int>(st.integer(2));
  r.estimated_cpu_s = st.real(3);
  r.spent_cpu_s = st.real(4);
  r.outcome = st.text(5);
  r.reason = st.text(6);
  return r;
}

std::optional<RefinementRoundRecord> last_round_of(sql::Connection& db, Id sweep) {
  auto st = db.prepare(std::string("SELECT ") + kRoundColumns + " WHERE sweep_id = ?1 ORDER BY round DESC LIMIT 1");
  st.bind(1, sweep);
  if (!st.step()) return std::nullopt;
  return round_at(st);
}

// From the counts kept per state (migration 008): no scan of the sweep's queued jobs.
int active_jobs(sql::Connection& db, Id sweep) {
  std::string sql = "SELECT COALESCE(SUM(jobs), 0) FROM sweep_counts WHERE sweep_id = ?1 AND state IN ";
  sql += store_sql::unfinished();
  auto st = db.prepare(sql);
  st.bind(1, sweep);
  st.step();
  return static_cast<int>(st.integer(0));
}

}  // namespace

void Store::insert_round_in(Id sweep, const RefinementRoundRecord& round, int jobs) {
  db_.prepare(
         "INSERT INTO refinement_rounds (sweep_id, round, planned_at, jobs, estimated_cpu_s, spent_cpu_s, outcome,"
         " reason) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)")
      .bind(1, sweep)
      .bind(2, round.round)
      .bind(3, round.planned_at)
      .bind(4, jobs)
      .bind(5, round.estimated_cpu_s)
      .bind(6, round.spent_cpu_s)
      .bind(7, round.outcome)
      .bind(8, round.reason)
      .run();
  auto insert = db_.prepare(
      "INSERT INTO refinement_decisions (sweep_id, round, seq, kind, pressure, mu, gamma, seeds, jobs, reason)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  for (std::size_t k = 0; k < round.decisions.size(); ++k) {
    const RefinementDecisionRecord& d = round.decisions[k];
    insert.reset();
    insert.bind(1, sweep).bind(2, round.round).bind(3, static_cast<std::int64_t>(k)).bind(4, d.kind);
    insert.bind(5, d.pressure).bind(6, d.mu).bind(7, d.gamma).bind(8, d.seeds_json).bind(9, d.jobs).bind(10, d.reason);
    insert.run();
  }
}

RefinementFacts Store::refinement_facts(Id sweep) {
  std::lock_guard lock(mutex_);  // one connection: the reads below see one state
  RefinementFacts f;
  {
    auto st = db_.prepare("SELECT spec FROM sweeps WHERE id = ?1");
    st.bind(1, sweep);
    if (st.step()) f.spec_json = st.text(0);
  }
  // r.job_id = j.id: the result this job computed, not one it reused.
  auto st = db_.prepare(
      "SELECT j.pressure, j.mu, j.gamma, j.seed, j.state, r.delta_phi, r.job_id = j.id,"
      " coalesce(r.cpu_time_s, r.wall_time_s), j.estimated_s"
      " FROM jobs j LEFT JOIN results r ON r.id = j.result_id WHERE j.sweep_id = ?1 ORDER BY j.id");
  st.bind(1, sweep);
  double estimated = 0;
  int with_estimate = 0;
  while (st.step()) {
    RefinementJob j;
    j.pressure = st.real(0);
    j.mu = st.real(1);
    j.gamma = st.real(2);
    j.seed = st.integer(3);
    const JobState state = store_sql::state_at(st, 4);
    j.finished = is_final(state);
    if (state == JobState::done) j.delta_phi = st.optional_real(5);
    if (!is_final(state)) ++f.active;
    if (state == JobState::cancelled) ++f.cancelled;
    if (state == JobState::done && !st.is_null(6) && st.integer(6) == 1) {
      const double cpu = st.optional_real(7).value_or(0);
      ++f.computed;
      f.spent_cpu_s += cpu;
      f.largest_job_cpu_s = std::max(f.largest_job_cpu_s, cpu);
    }
    if (const auto e = st.optional_real(8); e && *e > 0) {
      estimated += *e;
      ++with_estimate;
    }
    f.jobs.push_back(j);
  }
  if (with_estimate > 0) f.mean_estimated_s = estimated / with_estimate;
  f.last_round = last_round_of(db_, sweep);
  return f;
}

std::optional<RefinementRoundRecord> Store::last_round(Id sweep) {
  std::lock_guard lock(mutex_);
  return last_round_of(db_, sweep);
}

int Store::add_round(Id sweep, const RefinementRoundRecord& round, const std::vector<NewJob>& jobs, int max_attempts,
                     double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  const auto last = last_round_of(db_, sweep);
  if (!last || last->round + 1 != round.round || last->outcome != "batch" || active_jobs(db_, sweep) > 0) return -1;
  int priority = 0;
  {
    auto st = db_.prepare("SELECT priority FROM sweeps WHERE id = ?1");
    st.bind(1, sweep);
    if (!st.step()) return -1;
    priority = static_cast<int>(st.integer(0));
  }
  const int added = insert_jobs_in(sweep, priority, jobs, max_attempts, now, nullptr).first;
  insert_round_in(sweep, round, added);
  tx.commit();
  return added;
}

std::vector<RefinementRoundRecord> Store::refinement_rounds(Id sweep) {
  std::lock_guard lock(mutex_);
  std::vector<RefinementRoundRecord> rounds;
  auto st = db_.prepare(std::string("SELECT ") + kRoundColumns + " WHERE sweep_id = ?1 ORDER BY round");
  st.bind(1, sweep);
  while (st.step()) rounds.push_back(round_at(st));
  auto d = db_.prepare(
      "SELECT round, kind, pressure, mu, gamma, seeds, jobs, reason FROM refinement_decisions"
      " WHERE sweep_id = ?1 ORDER BY round, seq");
  d.bind(1, sweep);
  std::size_t k = 0;
  while (d.step()) {
    const int round = static_cast<int>(d.integer(0));
    while (k < rounds.size() && rounds[k].round < round) ++k;
    if (k == rounds.size()) break;
    RefinementDecisionRecord r;
    r.kind = d.text(1);
    r.pressure = d.optional_real(2);
    r.mu = d.optional_real(3);
    r.gamma = d.optional_real(4);
    r.seeds_json = d.text(5);
    r.jobs = static_cast<int>(d.integer(6));
    r.reason = d.text(7);
    rounds[k].decisions.push_back(std::move(r));
  }
  return rounds;
}

int Store::unfinished_jobs(Id sweep) {
  std::lock_guard lock(mutex_);
  return active_jobs(db_, sweep);
}

double Store::spent_cpu_s(Id sweep) {
  std::lock_guard lock(mutex_);
  std::string sql =
      "SELECT coalesce(SUM(coalesce(r.cpu_time_s, r.wall_time_s)), 0) FROM jobs j JOIN results r"
      " ON r.id = j.result_id AND r.job_id = j.id WHERE j.sweep_id = ?1 AND j.state = ";
  sql += store_sql::sql_state(JobState::done);
  auto st = db_.prepare(sql);
  st.bind(1, sweep);
  st.step();
  return st.real(0);
}

std::vector<Id> Store::refining_sweeps() {
  std::lock_guard lock(mutex_);
  std::vector<Id> out;
  auto st = db_.prepare(
      "SELECT r.sweep_id FROM refinement_rounds r WHERE r.outcome = 'batch' AND r.round ="
      " (SELECT MAX(round) FROM refinement_rounds WHERE sweep_id = r.sweep_id) ORDER BY r.sweep_id");
  while (st.step()) out.push_back(st.integer(0));
  return out;
}

}  // namespace dilatancy::service
