#include "store.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "log_line.hpp"
#include "migrations.hpp"
#include "store_sql.hpp"

namespace dilatancy::service {

namespace {

using store_sql::sql_state;
using store_sql::sql_states;
using store_sql::state_at;
using store_sql::unfinished;

// The preset a sweep ran with: its spec's, a campaign's, or the default.
constexpr const char* kPresetOfSweep =
    "coalesce(json_extract(sw.spec, '$.preset'), json_extract(sw.spec, '$.campaign.preset'), 'standard')";

// Result filters in SQL: numbers match within a relative 1e-9, so a value that went through
// decimal text and back still finds its row.
std::string filter_sql(const ResultFilter& f, const char* table) {
  std::string where = " WHERE 1";
  // As a BETWEEN (every swept value is >= 0), so the index results_by_params serves it.
  auto near = [&](const char* col, int index) {
    const std::string q = "?" + std::to_string(index);
    where += std::string(" AND ") + table + "." + col + " BETWEEN " + q + " * (1 - 1e-9) AND " + q + " * (1 + 1e-9)";
  };
  if (f.pressure) near("pressure", 1);
  if (f.mu) near("mu", 2);
  if (f.gamma) near("gamma", 3);
  if (f.gamma_min) where += std::string(" AND ") + table + ".gamma >= ?4 * (1 - 1e-9)";
  if (f.gamma_max) where += std::string(" AND ") + table + ".gamma <= ?5 * (1 + 1e-9)";
  // ?7 and ?8 are the page's limit and offset; the open-ended filters come after them.
  int k = 9;
  for (std::size_t i = 0; i < f.params.size(); ++i, k += 2)
    where += " AND abs(json_extract(j.params, ?" + std::to_string(k) + ") - ?" + std::to_string(k + 1) +
             ") <= 1e-9 * abs(?" + std::to_string(k + 1) + ")";
  if (f.preset) where += " AND " + std::string(kPresetOfSweep) + " = ?" + std::to_string(k++);
  for (const auto& [column, value] : f.provenance)  // column: one of kProvenanceKeys, checked by the route
    where += std::string(" AND ") + "r." + column + " = ?" + std::to_string(k++);
  return where;
}

void bind_filter(sql::Statement& st, const ResultFilter& f) {
  if (f.pressure) st.bind(1, *f.pressure);
  if (f.mu) st.bind(2, *f.mu);
  if (f.gamma) st.bind(3, *f.gamma);
  if (f.gamma_min) st.bind(4, *f.gamma_min);
  if (f.gamma_max) st.bind(5, *f.gamma_max);
  if (f.sweep) st.bind(6, *f.sweep);
  int k = 9;
  for (const auto& p : f.params) {
    st.bind(k++, "$." + p.key);
    st.bind(k++, p.value);
  }
  if (f.preset) st.bind(k++, *f.preset);
  for (const auto& pv : f.provenance) st.bind(k++, pv.second);
}

// Without a sweep: one row per stored result. With one: one row per done job of the sweep.
// The result routes' order: the point, then the job. For one sweep, through its jobs' own copy
// of the point (a result's point is its identity's, so the jobs' equals it), which the index
// jobs_by_sweep_point holds in that order: a page of a 10^5-job sweep is read, not sorted.
std::string results_order(const ResultFilter& f) {
  return f.sweep ? " ORDER BY j.pressure, j.mu, j.gamma, j.seed, j.id" : " ORDER BY r.pressure, r.mu, r.gamma, r.seed, j.id";
}

// The filter names the sweep and nothing else: its count is the sweep's done jobs.
bool sweep_only(const ResultFilter& f) {
  return f.sweep && !f.pressure && !f.mu && !f.gamma && !f.gamma_min && !f.gamma_max && f.params.empty() && !f.preset &&
         f.provenance.empty();
}

std::string results_from(const ResultFilter& f, bool with_sweep = false) {
  const std::string sweeps = with_sweep || f.preset ? " LEFT JOIN sweeps sw ON sw.id = j.sweep_id" : "";
  if (f.sweep)
    return " FROM jobs j JOIN results r ON r.id = j.result_id" + sweeps + filter_sql(f, "r") +
           " AND j.sweep_id = ?6 AND j.state = " + sql_state(JobState::done);
  return " FROM results r JOIN jobs j ON j.id = r.job_id" + sweeps + filter_sql(f, "r");
}

// The result routes' columns: the job, the point, every measured field of the table
// (dilatancy/result_fields.hpp) by its name, the engine version and the time. Columns after these in a
// statement start at kResultColumnCount.
constexpr std::size_t kResultColumnCount = 6 + kResultFieldCount + 2;
const std::string& result_columns() {
  static const std::string sql = [] {
    std::string s = "SELECT j.id, j.sweep_id, r.pressure, r.gamma, r.mu, r.seed";
    for (const ResultField& f : kResultFields) s += std::string(", r.") + f.name;
    return s + ", r.engine_version, r.finished_at";
  }();
  return sql;
}

// A row of result_columns(), read in the order they were named.
ResultRecord result_record(const sql::Statement& st) {
  ResultRecord r;
  int c = 0;
  r.job_id = st.integer(c++);
  r.sweep_id = st.integer(c++);
  r.pressure = st.real(c++);
  r.gamma = st.real(c++);
  r.mu = st.real(c++);
  r.seed = st.integer(c++);
  for (std::size_t i = 0; i < kResultFieldCount; ++i) r.values[i] = st.optional_real(c++);
  r.engine_version = st.text(c++);
  r.finished_at = st.real(c++);
  return r;
}

// The results table's INSERT: the point, every measured field, the rest of what is reported.
const std::string& result_insert() {
  static const std::string sql = [] {
    std::string cols = "identity, job_id, pressure, gamma, mu, seed";
    for (const ResultField& f : kResultFields) cols += std::string(", ") + f.name;
    cols += ", result, engine_version, git_commit, build_type, host, worker_id, started_at, finished_at,"
            " wall_time_s, snapshot, slurm_job, cpu_time_s";
    const std::size_t n = 6 + kResultFieldCount + 12;
    std::string values;
    for (std::size_t k = 1; k <= n; ++k) values += (k > 1 ? ", ?" : "?") + std::to_string(k);
    return "INSERT INTO results (" + cols + ") VALUES (" + values + ") ON CONFLICT (identity) DO NOTHING";
  }();
  return sql;
}

constexpr const char* kJobColumns =
    "SELECT id, sweep_id, state, params, identity, pressure, gamma, mu, seed, attempts,"
    " max_attempts, worker_id, progress, error, reused, created_at, started_at, finished_at,"
    " result_id, host, slurm_job, estimated_s FROM jobs";

// A row of kJobColumns.
JobRecord job_record(const sql::Statement& st) {
  JobRecord j;
  j.id = st.integer(0);
  j.sweep_id = st.integer(1);
  j.state = state_at(st, 2);
  j.params_json = st.text(3);
  j.identity = st.text(4);
  j.pressure = st.real(5);
  j.gamma = st.real(6);
  j.mu = st.real(7);
  j.seed = st.integer(8);
  j.attempts = st.integer(9);
  j.max_attempts = st.integer(10);
  j.worker_id = st.optional_text(11);
  j.progress_json = st.optional_text(12);
  j.error = st.optional_text(13);
  j.reused = st.integer(14) != 0;
  j.created_at = st.real(15);
  j.started_at = st.optional_real(16);
  j.finished_at = st.optional_real(17);
  if (!st.is_null(18)) j.result_id = st.integer(18);
  j.host = st.optional_text(19);
  j.slurm_job = st.optional_text(20);
  j.estimated_s = st.optional_real(21);
  return j;
}

constexpr const char* kLeftAsIs =
    "; refusing to start on it, and leaving it as it is (restore it from a backup, or move it away to start "
    "a new database there)";

// Before SQLite opens the file (opening creates it when absent): a file that exists and is not
// empty must start with SQLite's header, else the server would refuse it only at the first
// query, with SQLite's bare "file is not a database". A zero-length file is what SQLite itself
// creates before the first write (a server stopped at that moment leaves one): it holds
// nothing, so it is taken as a new database, with a notice.
const std::string& inspect_database_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return path;  // a new database
  if (!fs::is_regular_file(st)) throw sql::Error("database " + path + " is not a regular file" + kLeftAsIs);
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw sql::Error("cannot read database " + path + ": " + ec.message());
  if (size == 0) {
    // With a non-empty -wal beside it the pages are there, and SQLite reads them (checked next).
    const std::uintmax_t wal = fs::file_size(path + "-wal", ec);
    if (ec || wal == 0) log_line("%s is empty (0 bytes): starting a new database in it", path.c_str());
    return path;
  }
  static constexpr char kHeader[] = "SQLite format 3";  // and its '\0': 16 bytes
  char head[sizeof kHeader] = {};
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sql::Error("cannot read database " + path);
  in.read(head, sizeof head);
  if (in.gcount() < static_cast<std::streamsize>(sizeof head) || std::memcmp(head, kHeader, sizeof head) != 0)
    throw sql::Error("database " + path + " is not an SQLite database (file is not a database: its " +
                     std::to_string(size) + " bytes do not start with SQLite's header)" + kLeftAsIs);
  return path;
}

// PRAGMA quick_check (the b-trees' structure, every page reachable, the file as long as its
// header says; 0.1 s for 60 MB with a warm cache here), before anything writes. A truncated or damaged
// file is refused with what SQLite found, rather than half-read and written on.
void check_database(sql::Connection& db, const std::string& path) {
  std::vector<std::string> problems;
  try {
    auto st = db.prepare("PRAGMA quick_check(5)");
    while (st.step()) problems.push_back(st.text(0));
  } catch (const sql::Error& e) {
    std::string what = e.what();
    if (const auto colon = what.find(": "); colon != std::string::npos) what = what.substr(colon + 2);
    // Corruption that stops the check itself: "file is not a database", "database disk image
    // is malformed" (a truncated file: its header counts more pages than it holds).
    if (e.is_corruption())
      throw sql::Error("database " + path + " is damaged or truncated (" + what + ")" + kLeftAsIs, e.code());
    throw sql::Error("cannot read database " + path + ": " + what, e.code());  // not the file's fault
  }
  if (problems.size() == 1 && problems[0] == "ok") return;
  std::string list;
  for (const std::string& p : problems) list += (list.empty() ? "" : "; ") + p;
  throw sql::Error("database " + path + " is damaged (database disk image is malformed: PRAGMA quick_check: " +
                   (list.empty() ? std::string("no answer") : list) + ")" + kLeftAsIs);
}

}  // namespace

Store::Store(const std::string& path) : db_(inspect_database_file(path)) {
  check_database(db_, path);
  // A database from a newer server is refused before anything here writes to it (even
  // switching its journal mode to WAL would change the file).
  const int latest = migrations().empty() ? 0 : migrations().back().version;
  {
    auto exists = db_.prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'schema_migrations'");
    if (exists.step() && schema_version() > latest)
      throw sql::Error("database schema version " + std::to_string(schema_version()) +
                       " is newer than this server's (" + std::to_string(latest) + "); refusing to touch it");
  }
  db_.exec("PRAGMA journal_mode = WAL");
  db_.exec("PRAGMA foreign_keys = ON");
  // SQLite's own page cache: 64 MiB, not the default 2 MiB, which a 10^5-job sweep's indexes
  // outgrow, so that every claim and heartbeat read its pages back from the file (issue 33).
  // The one connection keeps it valid between transactions.
  db_.exec("PRAGMA cache_size = -65536");
  // A transaction of 10^5 new jobs grows the WAL to some 200 MB; after a checkpoint it is cut
  // back to this, not kept at its largest.
  db_.exec("PRAGMA journal_size_limit = 67108864");
  db_.exec("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY,"
           " name TEXT NOT NULL, applied_at REAL NOT NULL)");
  // Every migration not recorded yet, in number order, rather than those above the highest
  // recorded: branches number their migrations apart (003 on one, 004 on another), and a
  // database that has 004 from one branch must still get 003 from the other once they merge.
  std::set<int> applied;
  {
    auto st = db_.prepare("SELECT version FROM schema_migrations");
    while (st.step()) applied.insert(static_cast<int>(st.integer(0)));
  }
  for (const Migration& m : migrations()) {
    if (applied.count(m.version)) continue;
    sql::Transaction tx(db_);
    db_.exec(m.sql);
    db_.prepare("INSERT INTO schema_migrations (version, name, applied_at) VALUES (?1, ?2, (julianday('now') - 2440587.5) * 86400.0)")
        .bind(1, m.version)
        .bind(2, m.name)
        .run();
    tx.commit();
  }
  add_result_columns();
}

// The measured fields' columns follow the table (dilatancy/result_fields.hpp), not a migration: a field
// the results table lacks gets its column, filled from each stored result's JSON where the
// engine that computed it reported the field (the JSON is kept whole), so adding a quantity is
// an entry in the table. Names come from the compiled table, never from input.
void Store::add_result_columns() {
  std::set<std::string> have;
  {
    auto st = db_.prepare("SELECT name FROM pragma_table_info('results')");
    while (st.step()) have.insert(st.text(0));
  }
  for (const ResultField& f : kResultFields) {
    if (have.count(f.name)) continue;
    sql::Transaction tx(db_);
    const std::string name = f.name;
    db_.exec("ALTER TABLE results ADD COLUMN " + name + " REAL");
    db_.exec("UPDATE results SET " + name + " = json_extract(result, '$." + name + "') WHERE json_type(result, '$." +
             name + "') IN ('real', 'integer')");
    tx.commit();
  }
}

int Store::schema_version() {
  auto st = db_.prepare("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
  st.step();
  return static_cast<int>(st.integer(0));
}

SweepCreated Store::create_sweep(const std::string& name, int priority, const std::string& spec_json,
                                 const std::vector<NewJob>& jobs, int max_attempts, double now,
                                 double estimated_job_s, bool estimate_measured,
                                 const std::vector<StudyTag>& study, const std::string& description,
                                 const std::string& tags_json, const RefinementRoundRecord* first_round) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  db_.prepare("INSERT INTO sweeps (name, priority, spec, created_at, estimated_job_s, estimate_measured, description, tags)"
              " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)")
      .bind(1, name)
      .bind(2, priority)
      .bind(3, spec_json)
      .bind(4, now)
      .bind(5, estimated_job_s > 0 ? std::optional<double>(estimated_job_s) : std::nullopt)
      .bind(6, estimate_measured ? 1 : 0)
      .bind(7, description)
      .bind(8, tags_json)
      .run();
  SweepCreated out;
  out.id = db_.last_insert_id();
  std::vector<Id> job_ids;  // by index in `jobs`, for the study's tags
  std::tie(out.jobs, out.reused) = insert_jobs_in(out.id, priority, jobs, max_attempts, now, &job_ids);
  if (first_round) insert_round_in(out.id, *first_round, out.jobs);
  auto tag = db_.prepare(
      "INSERT INTO study_points (sweep_id, job_id, reference, knob, value, preset) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for (const StudyTag& t : study) {
    tag.reset();
    tag.bind(1, out.id).bind(2, job_ids.at(t.job)).bind(3, t.reference).bind(4, t.knob).bind(5, t.value);
    if (t.preset.empty())
      tag.bind_null(6);
    else
      tag.bind(6, t.preset);
    tag.run();
  }
  tx.commit();
  return out;
}

std::pair<int, int> Store::insert_jobs_in(Id sweep, int priority, const std::vector<NewJob>& jobs, int max_attempts,
                                          double now, std::vector<Id>* ids) {
  int inserted = 0, reused = 0;
  if (ids) ids->reserve(jobs.size());
  auto find = db_.prepare("SELECT id FROM results WHERE identity = ?1");
  auto insert = db_.prepare(
      "INSERT INTO jobs (sweep_id, priority, identity, params, pressure, gamma, mu, seed, state,"
      " max_attempts, result_id, reused, created_at, finished_at, estimated_s)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)"
      " ON CONFLICT (sweep_id, identity) DO NOTHING");
  for (const NewJob& j : jobs) {
    find.reset();
    find.bind(1, j.identity);
    std::optional<Id> result;
    if (find.step()) result = find.integer(0);
    insert.reset();
    insert.bind(1, sweep).bind(2, priority).bind(3, j.identity).bind(4, j.params_json);
    insert.bind(5, j.pressure).bind(6, j.gamma).bind(7, j.mu).bind(8, j.seed);
    insert.bind(9, to_string(result ? JobState::done : JobState::queued)).bind(10, max_attempts).bind(11, result);
    insert.bind(12, result ? 1 : 0).bind(13, now);
    if (result)
      insert.bind(14, now);
    else
      insert.bind_null(14);
    insert.bind(15, j.estimated_s);
    insert.run();
    if (db_.changes() == 0) continue;
    if (ids) ids->push_back(db_.last_insert_id());
    ++inserted;
    if (result) ++reused;
  }
  // The sweep's counts (migration 008) recounted once, in the caller's transaction.
  db_.prepare("DELETE FROM sweep_counts WHERE sweep_id = ?1").bind(1, sweep).run();
  db_.prepare("INSERT INTO sweep_counts (sweep_id, state, jobs, reused, estimated, estimated_s)"
              " SELECT sweep_id, state, COUNT(*), SUM(reused), COUNT(estimated_s), COALESCE(SUM(estimated_s), 0)"
              " FROM jobs WHERE sweep_id = ?1 GROUP BY state")
      .bind(1, sweep)
      .run();
  return {inserted, reused};
}

std::vector<StudyRow> Store::study_rows(Id sweep) {
  std::lock_guard lock(mutex_);
  std::vector<StudyRow> rows;
  auto st = db_.prepare(
      "SELECT p.reference, p.knob, p.value, p.preset, j.id, j.state, j.params, j.pressure, j.gamma, j.mu,"
      " j.seed, r.delta_phi, r.delta_phi_err, r.cpu_time_s, r.wall_time_s"
      " FROM study_points p JOIN jobs j ON j.id = p.job_id LEFT JOIN results r ON r.id = j.result_id"
      " WHERE p.sweep_id = ?1 ORDER BY p.reference, p.knob, p.value, p.preset, j.seed, j.id");
  st.bind(1, sweep);
  while (st.step()) {
    StudyRow r;
    r.reference = static_cast<int>(st.integer(0));
    r.knob = st.text(1);
    r.value = st.optional_real(2);
    r.preset = st.is_null(3) ? "" : st.text(3);
    r.job_id = st.integer(4);
    r.state = state_at(st, 5);
    r.params_json = st.text(6);
    r.pressure = st.real(7);
    r.gamma = st.real(8);
    r.mu = st.real(9);
    r.seed = st.integer(10);
    r.delta_phi = st.optional_real(11);
    r.delta_phi_err = st.optional_real(12);
    r.cpu_time_s = st.optional_real(13);
    r.wall_time_s = st.optional_real(14);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<Id> Store::sweep_ids(const std::optional<std::string>& tag) {
  std::lock_guard lock(mutex_);
  std::vector<Id> ids;
  auto st = db_.prepare(tag ? "SELECT id FROM sweeps WHERE EXISTS (SELECT 1 FROM json_each(sweeps.tags) WHERE value = ?1)"
                              " ORDER BY id DESC"
                            : "SELECT id FROM sweeps ORDER BY id DESC");
  if (tag) st.bind(1, *tag);
  while (st.step()) ids.push_back(st.integer(0));
  return ids;
}

bool Store::set_notes(Id id, const std::optional<std::string>& description, const std::optional<std::string>& tags_json) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  db_.prepare("UPDATE sweeps SET description = coalesce(?2, description), tags = coalesce(?3, tags) WHERE id = ?1")
      .bind(1, id)
      .bind(2, description)
      .bind(3, tags_json)
      .run();
  if (db_.changes() == 0) return false;
  tx.commit();
  return true;
}

bool Store::sweep_exists(Id id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT 1 FROM sweeps WHERE id = ?1");
  st.bind(1, id);
  return st.step();
}

bool Store::job_exists(Id id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT 1 FROM jobs WHERE id = ?1");
  st.bind(1, id);
  return st.step();
}

std::optional<SweepRecord> Store::sweep(Id id, double now) {
  std::lock_guard lock(mutex_);
  auto row = db_.prepare(
      "SELECT id, name, priority, spec, created_at, estimated_job_s, estimate_measured, description, tags"
      " FROM sweeps WHERE id = ?1");
  row.bind(1, id);
  if (!row.step()) return std::nullopt;
  SweepRecord s;
  s.id = row.integer(0);
  s.name = row.text(1);
  s.priority = row.integer(2);
  s.spec_json = row.text(3);
  s.created_at = row.real(4);
  s.estimated_job_s = row.optional_real(5);
  s.estimate_measured = !row.is_null(6) && row.integer(6) != 0;
  s.description = row.text(7);
  s.tags_json = row.text(8);
  {
    // The counts kept per state as the jobs change (migration 008): a few rows, whatever the
    // sweep's size.
    auto st = db_.prepare("SELECT state, jobs, reused FROM sweep_counts WHERE sweep_id = ?1");
    st.bind(1, id);
    while (st.step()) {
      s.jobs.counts.of(state_at(st, 0)) = st.integer(1);
      s.jobs.reused += st.integer(2);
    }
  }
  static const std::string running = "SELECT COALESCE(SUM(MIN(1.0, MAX(0.0, COALESCE(json_extract(progress, '$.fraction'), 0)))), 0),"
                                     " AVG(CASE WHEN json_extract(progress, '$.fraction') > 0.02 THEN"
                                     "   (?2 - started_at) / json_extract(progress, '$.fraction') END)"
                                     " FROM jobs WHERE sweep_id = ?1 AND state = " + sql_state(JobState::running);
  auto st = db_.prepare(running);
  st.bind(1, id).bind(2, now);
  st.step();
  s.jobs.running_fraction = st.real(0);
  s.jobs.running_s_per_job = st.is_null(1) ? 0 : st.real(1);
  return s;
}

EtaFacts Store::eta_facts(Id id, double now, double lease_s) {
  std::lock_guard lock(mutex_);
  EtaFacts f;
  auto w = db_.prepare("SELECT COUNT(*) FROM workers WHERE last_seen >= ?1");
  w.bind(1, now - lease_s);
  w.step();
  f.workers = w.integer(0);

  // The work left: the queued jobs' from the counts kept per state (migration 008); the
  // running ones', less what they have done, from their rows (at most one per worker); the
  // longest left, an index seek per state (jobs_by_sweep_estimate).
  {
    auto queued = db_.prepare("SELECT jobs, estimated, estimated_s FROM sweep_counts WHERE sweep_id = ?1 AND state = " +
                              sql_state(JobState::queued));
    queued.bind(1, id);
    if (queued.step()) {
      f.left = queued.integer(0);
      f.left_estimated = queued.integer(1);
      f.left_estimated_s = std::max(0.0, queued.real(2));  // a running sum: no rounding below zero
    }
  }
  static const std::string running_sql =
      "SELECT COUNT(*), COUNT(estimated_s),"
      " SUM(estimated_s * (1.0 - MIN(1.0, MAX(0.0, COALESCE(json_extract(progress, '$.fraction'), 0)))))"
      " FROM jobs WHERE sweep_id = ?1 AND state = " + sql_state(JobState::running);
  auto running = db_.prepare(running_sql);
  running.bind(1, id);
  running.step();
  f.left += running.integer(0);
  f.left_estimated += running.integer(1);
  f.left_estimated_s += running.real(2);  // SUM of no rows is NULL: 0
  for (JobState state : {JobState::queued, JobState::running}) {
    auto longest = db_.prepare("SELECT MAX(estimated_s) FROM jobs WHERE sweep_id = ?1 AND state = " + sql_state(state));
    longest.bind(1, id);
    longest.step();
    f.longest_left_s = std::max(f.longest_left_s, longest.real(0));
  }

  auto own = db_.prepare(
      "SELECT COUNT(*), AVG(wall_time_s), SUM(wall_time_s), SUM(estimated_s), COUNT(estimated_s) FROM"
      " (SELECT r.wall_time_s, j.estimated_s FROM results r JOIN jobs j ON j.id = r.job_id"
      "  WHERE j.sweep_id = ?1 ORDER BY r.id DESC LIMIT 50)");
  own.bind(1, id);
  own.step();
  f.own = own.integer(0);
  f.own_mean_wall_s = own.is_null(1) ? 0 : own.real(1);
  f.own_wall_s = own.real(2);
  f.own_estimated_s = own.real(3);
  f.own_estimated = own.integer(4);

  const CostRatio recent = recent_ratio("r.wall_time_s", 50);
  f.recent_estimated = recent.results;
  f.recent_wall_ratio = recent.ratio;
  auto mean = db_.prepare("SELECT AVG(wall_time_s) FROM (SELECT wall_time_s FROM results ORDER BY id DESC LIMIT 50)");
  if (mean.step() && !mean.is_null(0)) f.recent_mean_wall_s = mean.real(0);
  return f;
}

int Store::cancel_sweep(Id id, double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  static const std::string cancel = "UPDATE jobs SET state = " + sql_state(JobState::cancelled) +
                                    ", finished_at = ?2, lease_expires = NULL"
                                    " WHERE sweep_id = ?1 AND state IN " + unfinished();
  auto st = db_.prepare(cancel);
  st.bind(1, id).bind(2, now).run();
  const int n = db_.changes();
  tx.commit();
  return n;
}

int Store::retry_sweep(Id id) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  static const std::string retry = "UPDATE jobs SET state = " + sql_state(JobState::queued) +
                                   ", attempts = 0, worker_id = NULL, lease_expires = NULL,"
                                   " progress = NULL, started_at = NULL, finished_at = NULL"
                                   " WHERE sweep_id = ?1 AND state = " + sql_state(JobState::failed);
  auto st = db_.prepare(retry);
  st.bind(1, id).run();
  const int n = db_.changes();
  tx.commit();
  return n;
}

bool Store::set_priority(Id id, int priority) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  db_.prepare("UPDATE sweeps SET priority = ?2 WHERE id = ?1").bind(1, id).bind(2, priority).run();
  if (db_.changes() == 0) return false;
  db_.prepare("UPDATE jobs SET priority = ?2 WHERE sweep_id = ?1").bind(1, id).bind(2, priority).run();
  tx.commit();
  return true;
}

std::optional<JobWithResult> Store::job(Id id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(std::string(kJobColumns) + " WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  JobWithResult out{job_record(st), std::nullopt, std::nullopt};
  if (!out.job.result_id) return out;
  auto r = db_.prepare(
      "SELECT result, engine_version, git_commit, build_type, seed, host, worker_id,"
      " started_at, finished_at, wall_time_s, job_id, slurm_job, cpu_time_s FROM results WHERE id = ?1");
  r.bind(1, *out.job.result_id);
  if (!r.step()) return out;
  out.result_json = r.text(0);
  ResultProvenance& p = out.provenance.emplace();
  p.engine_version = r.text(1);
  p.git_commit = r.text(2);
  p.build_type = r.text(3);
  p.seed = r.integer(4);
  p.host = r.text(5);
  p.worker_id = r.text(6);
  p.started_at = r.real(7);
  p.finished_at = r.real(8);
  p.wall_time_s = r.real(9);
  p.computed_by_job = r.integer(10);
  p.slurm_job = r.optional_text(11);
  p.cpu_time_s = r.optional_real(12);
  return out;
}

JobPage Store::sweep_jobs(Id sweep, const std::optional<JobState>& state, int limit, int offset) {
  std::lock_guard lock(mutex_);
  const std::string where = state ? " WHERE sweep_id = ?1 AND state = ?2" : " WHERE sweep_id = ?1";
  auto st = db_.prepare(std::string(kJobColumns) + where + " ORDER BY id LIMIT ?3 OFFSET ?4");
  st.bind(1, sweep).bind(3, limit).bind(4, offset);
  if (state) st.bind(2, to_string(*state));
  JobPage page;
  while (st.step()) page.jobs.push_back(job_record(st));
  // The total from the counts kept per state (migration 008), not a count of the sweep's jobs.
  auto count = db_.prepare(state ? "SELECT COALESCE(SUM(jobs), 0) FROM sweep_counts WHERE sweep_id = ?1 AND state = ?2"
                                 : "SELECT COALESCE(SUM(jobs), 0) FROM sweep_counts WHERE sweep_id = ?1");
  count.bind(1, sweep);
  if (state) count.bind(2, to_string(*state));
  count.step();
  page.total = count.integer(0);
  return page;
}

std::string export_worker_id(Id export_id) { return "export-" + std::to_string(export_id); }

std::optional<Claim> Store::claim(const ClaimRequest& q, double lease_s, double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  db_.prepare(
         "INSERT INTO workers (id, host, last_seen) VALUES (?1, ?2, ?3)"
         " ON CONFLICT (id) DO UPDATE SET host = excluded.host, last_seen = excluded.last_seen")
      .bind(1, q.worker_id)
      .bind(2, q.host)
      .bind(3, now)
      .run();
  // One statement picks and takes the job, inside an IMMEDIATE transaction: atomic. A pilot
  // with a time limit skips jobs estimated to run longer than it has left.
  static const std::string take =
      "UPDATE jobs SET state = " + sql_state(JobState::running) + ", attempts = attempts + 1, worker_id = ?1,"
      " lease_expires = ?2, started_at = ?3, progress = NULL, host = ?5, slurm_job = ?6"
      " WHERE id = (SELECT id FROM jobs WHERE state = " + sql_state(JobState::queued) +
      "   AND (?4 IS NULL OR estimated_s IS NULL OR estimated_s <= ?4)"
      "   ORDER BY priority DESC, id LIMIT 1)"
      " RETURNING id, sweep_id, attempts, params, identity";
  auto st = db_.prepare(take);
  st.bind(1, q.worker_id).bind(2, now + lease_s).bind(3, now).bind(4, q.max_estimated_s);
  st.bind(5, q.host).bind(6, q.slurm_job);
  std::optional<Claim> c;
  if (st.step())
    c = Claim{st.integer(0), st.integer(1), static_cast<int>(st.integer(2)), st.text(3), st.text(4)};
  st.reset();
  tx.commit();
  return c;
}

ExportCreated Store::export_jobs(int limit, std::optional<Id> sweep, double lease_s, double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);  // durable: the jobs are promised to a file that may live for days
  ExportCreated out;
  out.lease_expires = now + lease_s;
  db_.prepare("INSERT INTO exports (created_at, lease_expires, jobs) VALUES (?1, ?2, 0)")
      .bind(1, now)
      .bind(2, out.lease_expires)
      .run();
  out.id = db_.last_insert_id();
  static const std::string take =
      "UPDATE jobs SET state = " + sql_state(JobState::running) + ", attempts = attempts + 1, worker_id = ?1,"
      " lease_expires = ?2, started_at = ?3, progress = NULL, host = 'offline', slurm_job = NULL"
      " WHERE id IN (SELECT id FROM jobs WHERE state = " + sql_state(JobState::queued) +
      " AND (?4 IS NULL OR sweep_id = ?4)"
      "   ORDER BY priority DESC, id LIMIT ?5)"
      " RETURNING id, sweep_id, attempts, params, identity";
  auto st = db_.prepare(take);
  st.bind(1, export_worker_id(out.id)).bind(2, out.lease_expires).bind(3, now).bind(4, sweep);
  st.bind(5, limit);
  while (st.step())
    out.jobs.push_back({st.integer(0), st.integer(1), static_cast<int>(st.integer(2)), st.text(3), st.text(4)});
  st.reset();
  std::sort(out.jobs.begin(), out.jobs.end(), [](const Claim& a, const Claim& b) { return a.job_id < b.job_id; });
  db_.prepare("UPDATE exports SET jobs = ?2 WHERE id = ?1")
      .bind(1, out.id)
      .bind(2, static_cast<std::int64_t>(out.jobs.size()))
      .run();
  tx.commit();
  return out;
}

std::vector<std::pair<Id, std::string>> Store::jobs_without_estimate() {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<Id, std::string>> out;
  auto st = db_.prepare("SELECT id, params FROM jobs WHERE estimated_s IS NULL AND state IN " + unfinished());
  while (st.step()) out.emplace_back(st.integer(0), st.text(1));
  return out;
}

void Store::set_estimate(Id job_id, double estimated_s) {
  std::lock_guard lock(mutex_);
  db_.prepare("UPDATE jobs SET estimated_s = ?2 WHERE id = ?1").bind(1, job_id).bind(2, estimated_s).run();
}

std::optional<Store::JobIdentity> Store::job_identity(Id id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT identity, pressure, gamma, mu, seed FROM jobs WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return JobIdentity{st.text(0), st.real(1), st.real(2), st.real(3), st.integer(4)};
}

HoldState Store::heartbeat(const Hold& h, const std::string& progress_json, double lease_s,
                           double now, Id* sweep_id) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  db_.prepare("UPDATE workers SET last_seen = ?2 WHERE id = ?1").bind(1, h.worker_id).bind(2, now).run();
  auto st = db_.prepare("SELECT state, worker_id, attempts, sweep_id FROM jobs WHERE id = ?1");
  st.bind(1, h.job_id);
  if (!st.step()) return HoldState::lost;
  *sweep_id = st.integer(3);
  const JobState state = state_at(st, 0);
  const bool mine = st.optional_text(1) == h.worker_id && st.integer(2) == h.attempt;
  st.reset();
  if (!mine) {
    tx.commit();
    return HoldState::lost;
  }
  if (state == JobState::cancelled) {
    tx.commit();
    return HoldState::cancelled;
  }
  if (state != JobState::running) {
    tx.commit();
    return HoldState::lost;
  }
  db_.prepare("UPDATE jobs SET lease_expires = ?2, progress = ?3 WHERE id = ?1")
      .bind(1, h.job_id)
      .bind(2, now + lease_s)
      .bind(3, progress_json)
      .run();
  tx.commit();
  return HoldState::current;
}

std::vector<JobChange> Store::store_result(Id job_id, const ResultRecord& r, double now,
                                           bool* duplicate, bool* found) {
  PendingResult p;
  p.job_id = job_id;
  p.row = &r;
  p.now = now;
  result_commits_.submit(p);  // returns once durable; a failure of the whole commit throws here
  if (p.error) std::rethrow_exception(p.error);
  *duplicate = p.duplicate;
  *found = p.found;
  return std::move(p.changed);
}

// One transaction, one fsync, for the results that arrived together; each in a savepoint of
// its own, so that one that cannot be stored is rolled back alone.
void Store::commit_results(const std::vector<PendingResult*>& batch) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  for (PendingResult* p : batch) {
    db_.exec("SAVEPOINT result");
    try {
      p->changed = store_result_in(p->job_id, *p->row, p->now, &p->duplicate, &p->found);
      // The checkpoints of the jobs it made done go with the same commit: no reader sees a
      // done job that still holds one.
      for (const JobChange& c : p->changed)
        db_.prepare("DELETE FROM checkpoints WHERE job_id = ?1").bind(1, c.job_id).run();
      db_.exec("RELEASE result");
    } catch (...) {
      p->error = std::current_exception();
      p->changed.clear();
      db_.exec("ROLLBACK TO result");
      db_.exec("RELEASE result");
    }
  }
  tx.commit();
}

std::vector<JobChange> Store::store_result_in(Id job_id, const ResultRecord& r, double now, bool* duplicate,
                                              bool* found) {
  std::vector<JobChange> changed;
  auto st = db_.prepare("SELECT identity FROM jobs WHERE id = ?1");
  st.bind(1, job_id);
  *found = st.step();
  if (!*found) return changed;
  const std::string identity = st.text(0);
  st.reset();
  db_.prepare("UPDATE workers SET last_seen = ?2 WHERE id = ?1").bind(1, r.worker_id).bind(2, now).run();

  auto ins = db_.prepare(result_insert());
  // In result_insert()'s order: the point, every measured field, then what was reported.
  int k = 0;
  const auto bind = [&](const auto& v) { ins.bind(++k, v); };
  bind(identity);
  bind(job_id);
  bind(r.pressure);
  bind(r.gamma);
  bind(r.mu);
  bind(r.seed);
  for (const std::optional<double>& v : r.values) bind(v);
  for (const std::string* t : {&r.result_json, &r.engine_version, &r.git_commit, &r.build_type, &r.host, &r.worker_id})
    bind(*t);
  bind(r.started_at);
  bind(r.finished_at);
  bind(r.wall_time_s);
  bind(r.snapshot_json);
  bind(r.slurm_job);
  bind(r.cpu_time_s);
  ins.run();
  *duplicate = db_.changes() == 0;

  auto rid = db_.prepare("SELECT id FROM results WHERE identity = ?1");
  rid.bind(1, identity);
  rid.step();
  const Id result_id = rid.integer(0);

  // Every job still waiting on this identity is done now, whichever sweep it belongs to; the
  // reporting job too if its lease had run out meanwhile. Cancelled jobs stay cancelled.
  static const std::string done =
      "UPDATE jobs SET state = " + sql_state(JobState::done) + ", result_id = ?2, finished_at = ?3, lease_expires = NULL,"
      " error = NULL, reused = (id <> ?4 AND ?5)"
      " WHERE identity = ?1 AND (state IN " + unfinished() + " OR (id = ?4 AND state = " + sql_state(JobState::failed) + "))"
      " RETURNING id, sweep_id";
  auto upd = db_.prepare(done);
  upd.bind(1, identity).bind(2, result_id).bind(3, now).bind(4, job_id).bind(5, 1);
  while (upd.step()) changed.push_back({upd.integer(0), upd.integer(1)});
  upd.reset();
  return changed;
}

std::optional<JobChange> Store::fail(const Hold& h, const std::string& error, bool retryable,
                                     double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  auto c = fail_in(h, error, retryable, now);
  tx.commit();
  return c;
}

Store::ImportOutcome Store::import_batch(const std::vector<ImportedResult>& results,
                                         const std::vector<ImportedFailure>& failures, double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_);
  ImportOutcome out;
  for (const ImportedResult& r : results) {
    bool duplicate = false, found = false;
    for (const JobChange& c : store_result_in(r.job, r.row, now, &duplicate, &found)) out.changed.push_back(c);
    (duplicate ? out.duplicates : out.stored) += 1;
  }
  for (const ImportedFailure& f : failures) {
    if (auto c = fail_in(f.hold, f.error, f.retryable, now)) {
      ++out.failed;
      out.changed.push_back(*c);
    } else {
      ++out.ignored;  // no longer the export's attempt (its lease ran out, another worker took it)
    }
  }
  tx.commit();
  return out;
}

std::optional<JobChange> Store::fail_in(const Hold& h, const std::string& error, bool retryable, double now) {
  static const std::string fail =
      "UPDATE jobs SET state = CASE WHEN ?4 AND attempts < max_attempts THEN " + sql_state(JobState::queued) +
      " ELSE " + sql_state(JobState::failed) + " END,"
      " error = ?5, worker_id = CASE WHEN ?4 AND attempts < max_attempts THEN NULL ELSE worker_id END,"
      " lease_expires = NULL, finished_at = CASE WHEN ?4 AND attempts < max_attempts THEN NULL ELSE ?6 END"
      " WHERE id = ?1 AND worker_id = ?2 AND attempts = ?3 AND state = " + sql_state(JobState::running) +
      " RETURNING id, sweep_id";
  auto st = db_.prepare(fail);
  st.bind(1, h.job_id).bind(2, h.worker_id).bind(3, h.attempt).bind(4, retryable ? 1 : 0);
  st.bind(5, error).bind(6, now);
  std::optional<JobChange> c;
  if (st.step()) c = JobChange{st.integer(0), st.integer(1)};
  st.reset();
  return c;
}

std::optional<JobChange> Store::release(const Hold& h) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  static const std::string requeue =
      "UPDATE jobs SET state = " + sql_state(JobState::queued) + ", attempts = attempts - 1, worker_id = NULL,"
      " lease_expires = NULL, progress = NULL, started_at = NULL"
      " WHERE id = ?1 AND worker_id = ?2 AND attempts = ?3 AND state = " + sql_state(JobState::running) +
      " RETURNING id, sweep_id";
  auto st = db_.prepare(requeue);
  st.bind(1, h.job_id).bind(2, h.worker_id).bind(3, h.attempt);
  std::optional<JobChange> c;
  if (st.step()) c = JobChange{st.integer(0), st.integer(1)};
  st.reset();
  tx.commit();
  return c;
}

std::vector<JobChange> Store::expire_leases(double now) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  std::vector<JobChange> changed;
  static const std::string expire =
      "UPDATE jobs SET"
      " state = CASE WHEN attempts < max_attempts THEN " + sql_state(JobState::queued) + " ELSE " +
      sql_state(JobState::failed) + " END,"
      " error = 'lease expired: worker ' || worker_id || ' stopped heartbeating (attempt ' ||"
      "   attempts || ' of ' || max_attempts || ')',"
      " worker_id = CASE WHEN attempts < max_attempts THEN NULL ELSE worker_id END,"
      " finished_at = CASE WHEN attempts < max_attempts THEN NULL ELSE ?1 END,"
      " lease_expires = NULL"
      " WHERE state = " + sql_state(JobState::running) + " AND lease_expires < ?1 RETURNING id, sweep_id";
  auto st = db_.prepare(expire);
  st.bind(1, now);
  while (st.step()) changed.push_back({st.integer(0), st.integer(1)});
  st.reset();
  tx.commit();
  return changed;
}

ResultPage Store::results(const ResultFilter& f, int limit, int offset) {
  std::lock_guard lock(mutex_);
  const std::string from = results_from(f);
  ResultPage page;
  if (sweep_only(f)) {
    // The page's jobs picked from the index jobs_by_sweep_point alone (the rows skipped by the
    // offset are index entries, not joins), then only those joined to their results: a page
    // deep into a 10^5-job sweep costs milliseconds, not the store's lock for 100 ms.
    static const std::string page_sql =
        result_columns() + " FROM (SELECT id FROM jobs WHERE sweep_id = ?1 AND state = " + sql_state(JobState::done) +
        "   ORDER BY pressure, mu, gamma, seed, id LIMIT ?2 OFFSET ?3) p"
        " JOIN jobs j ON j.id = p.id JOIN results r ON r.id = j.result_id" + results_order(f);
    auto st = db_.prepare(page_sql);
    st.bind(1, *f.sweep).bind(2, limit).bind(3, offset);
    while (st.step()) page.results.push_back(result_record(st));
  } else {
    auto st = db_.prepare(result_columns() + from + results_order(f) + " LIMIT ?7 OFFSET ?8");
    bind_filter(st, f);
    st.bind(7, limit).bind(8, offset);
    while (st.step()) page.results.push_back(result_record(st));
  }
  if (sweep_only(f)) {  // the counts kept per state (migration 008), not a join of every row
    auto count = db_.prepare("SELECT COALESCE(SUM(jobs), 0) FROM sweep_counts WHERE sweep_id = ?1 AND state = " +
                             sql_state(JobState::done));
    count.bind(1, *f.sweep);
    count.step();
    page.total = count.integer(0);
    return page;
  }
  auto count = db_.prepare("SELECT COUNT(*)" + from);
  bind_filter(count, f);
  count.step();
  page.total = count.integer(0);
  return page;
}

void Store::for_each_result(const ResultFilter& f, const std::function<void(const ResultRecord&)>& row) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(result_columns() + results_from(f) + results_order(f));
  bind_filter(st, f);
  while (st.step()) row(result_record(st));
}

void Store::for_each_result_with_provenance(
    const ResultFilter& f,
    const std::function<void(const ResultRecord&, const std::string&, const ResultOrigin&)>& row) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(result_columns() + ", j.params, " + kPresetOfSweep +
                        ", r.git_commit, r.build_type, r.host, r.worker_id, r.started_at, r.wall_time_s" +
                        results_from(f, true) + results_order(f));
  bind_filter(st, f);
  constexpr int c = kResultColumnCount;  // j.params, then the origin
  while (st.step()) {
    const ResultOrigin origin{st.text(c + 1), st.text(c + 2), st.text(c + 3), st.text(c + 4),
                              st.text(c + 5), st.real(c + 6), st.real(c + 7)};
    row(result_record(st), st.text(c), origin);
  }
}

void Store::for_each_result_with_params(const ResultFilter& f,
                                        const std::function<void(const ResultRecord&, const std::string&)>& row) {
  std::lock_guard lock(mutex_);
  // j.params comes after result_columns(). Without `sweep`, j is the job that
  // computed the result: its params are the result's identity (less the engine version).
  auto st = db_.prepare(result_columns() + ", j.params" + results_from(f) + results_order(f));
  bind_filter(st, f);
  while (st.step()) row(result_record(st), st.text(kResultColumnCount));
}

std::optional<std::string> Store::snapshot(Id job_id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT r.snapshot FROM jobs j JOIN results r ON r.id = j.result_id WHERE j.id = ?1");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  return st.optional_text(0);
}

int Store::active_workers(double now, double window) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT COUNT(*) FROM workers WHERE last_seen >= ?1");
  st.bind(1, now - window);
  st.step();
  return static_cast<int>(st.integer(0));
}

std::vector<bool> Store::stored(const std::vector<std::string>& identities) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT 1 FROM results WHERE identity = ?1");
  std::vector<bool> out;
  out.reserve(identities.size());
  for (const std::string& id : identities) {
    st.reset();
    st.bind(1, id);
    out.push_back(st.step());
  }
  return out;
}

Store::SweepCost Store::sweep_cost(Id sweep) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(
      "SELECT COUNT(*), COALESCE(SUM(cpu_time_s), 0), COALESCE(SUM(wall_time_s), 0) FROM results"
      " WHERE id IN (SELECT result_id FROM jobs WHERE sweep_id = ?1 AND state = " + sql_state(JobState::done) + ")");
  st.bind(1, sweep);
  st.step();
  return {static_cast<int>(st.integer(0)), st.real(1), st.real(2)};
}

Store::CostRatio Store::recent_cost_ratio(int window) {
  std::lock_guard lock(mutex_);
  return recent_ratio("r.cpu_time_s", window);
}

Store::CostRatio Store::recent_ratio(const char* measured, int window) {
  auto st = db_.prepare(std::string("SELECT COUNT(*), SUM(m), SUM(est) FROM (SELECT ") + measured +
                        " AS m, j.estimated_s AS est FROM results r JOIN jobs j ON j.id = r.job_id"
                        " WHERE " + measured + " > 0 AND j.estimated_s > 0 ORDER BY r.id DESC LIMIT ?1)");
  st.bind(1, window);
  st.step();
  CostRatio out;
  out.results = static_cast<int>(st.integer(0));
  if (out.results > 0 && st.real(2) > 0) out.ratio = st.real(1) / st.real(2);
  return out;
}

bool Store::has_snapshot(Id job_id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(
      "SELECT r.snapshot IS NOT NULL FROM jobs j JOIN results r ON r.id = j.result_id WHERE j.id = ?1");
  st.bind(1, job_id);
  return st.step() && st.integer(0) != 0;
}

std::optional<JobEventRecord> Store::job_event(Id id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT id, sweep_id, state, progress, host, slurm_job FROM jobs WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return JobEventRecord{st.integer(0), st.integer(1), state_at(st, 2), st.optional_text(3), st.optional_text(4),
                        st.optional_text(5)};
}

// ---- checkpoints (issue 16) ----------------------------------------------------------------

HoldState Store::put_checkpoint(const Hold& h, const CheckpointRow& row, Id* sweep_id) {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  auto st = db_.prepare("SELECT state, worker_id, attempts, sweep_id FROM jobs WHERE id = ?1");
  st.bind(1, h.job_id);
  if (!st.step()) return HoldState::lost;
  *sweep_id = st.integer(3);
  const JobState state = state_at(st, 0);
  const bool mine = st.optional_text(1) == h.worker_id && st.integer(2) == h.attempt;
  st.reset();
  if (!mine || state != JobState::running) {
    tx.commit();
    return mine && state == JobState::cancelled ? HoldState::cancelled : HoldState::lost;
  }
  db_.prepare(
         "INSERT INTO checkpoints (job_id, attempt, worker_id, engine_version, step, phase, fraction, position,"
         " bytes, data, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"
         " ON CONFLICT (job_id) DO UPDATE SET attempt = excluded.attempt, worker_id = excluded.worker_id,"
         " engine_version = excluded.engine_version, step = excluded.step, phase = excluded.phase,"
         " fraction = excluded.fraction, position = excluded.position, bytes = excluded.bytes,"
         " data = excluded.data, created_at = excluded.created_at")
      .bind(1, h.job_id)
      .bind(2, h.attempt)
      .bind(3, h.worker_id)
      .bind(4, row.engine_version)
      .bind(5, row.step)
      .bind(6, row.phase)
      .bind(7, row.fraction)
      .bind(8, row.position)
      .bind(9, static_cast<std::int64_t>(row.data.size()))
      .bind_blob(10, row.data)
      .bind(11, row.created_at)
      .run();
  tx.commit();
  return HoldState::current;
}

std::optional<CheckpointRow> Store::checkpoint(Id job_id, bool with_data) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare(with_data ? "SELECT attempt, worker_id, engine_version, step, phase, fraction, position, bytes,"
                                    " created_at, data FROM checkpoints WHERE job_id = ?1"
                                  : "SELECT attempt, worker_id, engine_version, step, phase, fraction, position, bytes,"
                                    " created_at FROM checkpoints WHERE job_id = ?1");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  CheckpointRow c;
  c.attempt = static_cast<int>(st.integer(0));
  c.worker_id = st.text(1);
  c.engine_version = st.text(2);
  c.step = st.integer(3);
  c.phase = st.text(4);
  c.fraction = st.optional_real(5);
  c.position = st.text(6);
  c.bytes = st.integer(7);
  c.created_at = st.real(8);
  if (with_data) c.data = st.blob(9);
  return c;
}

std::optional<std::string> Store::job_params(Id job_id) {
  std::lock_guard lock(mutex_);
  auto st = db_.prepare("SELECT params FROM jobs WHERE id = ?1");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  return st.text(0);
}

int Store::prune_checkpoints() {
  std::lock_guard lock(mutex_);
  sql::Transaction tx(db_, sql::Durability::crash_safe);
  static const std::string prune =
      // Over the checkpoints (a few), each job looked up by its key: not a scan of every job.
      "DELETE FROM checkpoints WHERE (SELECT state FROM jobs WHERE id = checkpoints.job_id) NOT IN " + unfinished() +
      " RETURNING job_id";
  auto st = db_.prepare(prune);
  int n = 0;
  while (st.step()) ++n;
  st.reset();
  tx.commit();
  return n;
}

}  // namespace dilatancy::service
