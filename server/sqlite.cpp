#include "sqlite.hpp"

#include <sqlite3.h>

#include <atomic>
#include <cerrno>
#include <chrono>

#include "log_line.hpp"

namespace dilatancy::service::sql {

namespace {

// Whether the last error on `db` means "no space left": SQLITE_FULL (the unix VFS's answer to
// a short write with ENOSPC), or an I/O error (growing the -shm or -wal file, a size hint)
// whose errno says the filesystem or the quota is full.
bool out_of_space(sqlite3* db) {
  const int rc = sqlite3_extended_errcode(db);
  if ((rc & 0xff) == SQLITE_FULL) return true;
  if ((rc & 0xff) != SQLITE_IOERR) return false;
  const int e = sqlite3_system_errno(db);
  return e == ENOSPC || e == EDQUOT;
}

// One line on stderr when writes start failing for want of space, one when a commit gets
// through again; not one per refused request. One database per server, so one flag.
std::atomic<bool> g_storage_full{false};
std::atomic<double> g_storage_full_at{0};

[[noreturn]] void fail(sqlite3* db, std::string_view what) {
  if (!db) throw Error(std::string(what) + ": out of memory");
  const std::string detail = sqlite3_errmsg(db);
  if (out_of_space(db)) {
    const char* file = sqlite3_db_filename(db, "main");
    const std::string where = file && *file ? std::string(file) : "the database";
    g_storage_full_at = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    if (!g_storage_full.exchange(true))
      log_line("storage full: no space left for %s (%s): nothing can be written until space is freed",
               where.c_str(), detail.c_str());
    throw StorageFull("storage full: no space left on the filesystem of " + where + " (SQLite: " + detail +
                      "); nothing was written, try again once space is freed");
  }
  throw Error(std::string(what) + ": " + detail, sqlite3_extended_errcode(db));
}

}  // namespace

double last_storage_full_at() { return g_storage_full_at; }

bool Error::is_corruption() const noexcept {
  return (code_ & 0xff) == SQLITE_CORRUPT || (code_ & 0xff) == SQLITE_NOTADB;
}

Statement::Statement(sqlite3* db, std::string_view text) : db_(db) {
  if (sqlite3_prepare_v2(db, text.data(), static_cast<int>(text.size()), &stmt_, nullptr) != SQLITE_OK)
    fail(db, "prepare " + std::string(text.substr(0, 60)));
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int index, std::int64_t v) {
  if (sqlite3_bind_int64(stmt_, index, v) != SQLITE_OK) fail(db_, "bind");
  return *this;
}
Statement& Statement::bind(int index, double v) {
  if (sqlite3_bind_double(stmt_, index, v) != SQLITE_OK) fail(db_, "bind");
  return *this;
}
Statement& Statement::bind(int index, std::string_view v) {
  if (sqlite3_bind_text(stmt_, index, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail(db_, "bind");
  return *this;
}
Statement& Statement::bind_blob(int index, std::string_view v) {
  if (sqlite3_bind_blob64(stmt_, index, v.data(), static_cast<sqlite3_uint64>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail(db_, "bind");
  return *this;
}
Statement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) fail(db_, "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, "step");
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
std::int64_t Statement::integer(int c) const { return sqlite3_column_int64(stmt_, c); }
double Statement::real(int c) const { return sqlite3_column_double(stmt_, c); }
std::optional<double> Statement::optional_real(int c) const {
  if (is_null(c)) return std::nullopt;
  return real(c);
}
std::string Statement::text(int c) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c))) : std::string();
}
std::string Statement::blob(int c) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, c));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c))) : std::string();
}
std::optional<std::string> Statement::optional_text(int c) const {
  if (is_null(c)) return std::nullopt;
  return text(c);
}

Connection::Connection(const std::string& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    std::string msg = "cannot open database " + path + ": " + (db_ ? sqlite3_errmsg(db_) : "out of memory");
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  sqlite3_extended_result_codes(db_, 1);
}

Connection::~Connection() { sqlite3_close(db_); }

void Connection::exec(std::string_view script) {
  char* err = nullptr;
  const std::string text(script);
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    if (out_of_space(db_)) fail(db_, text.substr(0, 60));
    throw Error(msg, sqlite3_extended_errcode(db_));
  }
}

std::int64_t Connection::last_insert_id() const { return sqlite3_last_insert_rowid(db_); }
int Connection::changes() const { return sqlite3_changes(db_); }

void Connection::set_synchronous_full(bool full) {
  if (synchronous_full_ == static_cast<int>(full)) return;
  exec(full ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
  synchronous_full_ = full;
}

namespace {

// Ends whatever transaction is open on the connection. SQLite may already have rolled it back
// itself (it does for some errors, SQLITE_FULL among them), and then there is nothing to end.
void rollback_if_open(Connection& c) {
  if (sqlite3_get_autocommit(c.handle())) return;
  try {
    c.exec("ROLLBACK");
  } catch (...) {
  }
}

}  // namespace

Transaction::Transaction(Connection& c, Durability d) : c_(c) {
  // A transaction an earlier failure left open (a ROLLBACK that failed too) would make every
  // BEGIN fail from now on: end it first.
  rollback_if_open(c_);
  c_.set_synchronous_full(d == Durability::durable);
  c_.exec("BEGIN IMMEDIATE");
  changes_before_ = sqlite3_total_changes64(c_.handle());
}
Transaction::~Transaction() {
  if (!done_) rollback_if_open(c_);
}
void Transaction::commit() {
  try {
    c_.exec("COMMIT");
  } catch (...) {
    // A COMMIT that failed (no space for the WAL frames) can leave the transaction open;
    // nothing of it is in the database, and the next one must start clean.
    done_ = true;
    rollback_if_open(c_);
    throw;
  }
  done_ = true;
  // Space is back once a commit that wrote rows got through (one that changed nothing, an
  // empty claim, writes no page and proves nothing).
  if (sqlite3_total_changes64(c_.handle()) > changes_before_ && g_storage_full.exchange(false))
    log_line("storage: the database accepts writes again");
}

}  // namespace dilatancy::service::sql
