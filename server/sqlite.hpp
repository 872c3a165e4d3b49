#pragma once
// A thin RAII layer over SQLite's C API: a connection and prepared statements with typed
// binds. Used by the store only; nothing else in the service sees SQL.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "api_error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace dilatancy::service::sql {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, int code = 0) : std::runtime_error(what), code_(code) {}
  int code() const noexcept { return code_; }  // SQLite's extended result code; 0 when none
  // SQLITE_CORRUPT or SQLITE_NOTADB: the file itself is damaged, or no database at all.
  bool is_corruption() const noexcept;

 private:
  int code_;
};

// SQLite could not write for want of space: SQLITE_FULL, or an I/O error whose errno is
// ENOSPC or EDQUOT (the database's filesystem or the owner's quota is full). An ApiError, so a
// request it ends answers 503 {"error": ..., "field": "storage"} (the routes' handler adds
// Retry-After to every 503). The statement or transaction that hit it is rolled back
// (Transaction), and the connection stays usable: reads go on, and writes succeed again once
// space is freed, without a restart.
class StorageFull : public ApiError {
 public:
  explicit StorageFull(const std::string& message) : ApiError(503, message, "storage") {}
};

// When SQLite last refused a write for want of space (Unix seconds, wall clock; 0: never, in
// this process). Heartbeats refused then must not cost their workers the lease.
double last_storage_full_at();

class Statement {
 public:
  Statement(sqlite3* db, std::string_view text);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds by 1-based index. An empty optional binds NULL.
  Statement& bind(int index, std::int64_t v);
  Statement& bind(int index, int v) { return bind(index, static_cast<std::int64_t>(v)); }
  Statement& bind(int index, double v);
  Statement& bind(int index, std::string_view v);
  Statement& bind(int index, const char* v) { return bind(index, std::string_view(v)); }
  Statement& bind(int index, const std::string& v) { return bind(index, std::string_view(v)); }
  Statement& bind_null(int index);
  Statement& bind_blob(int index, std::string_view bytes);  // binary, as a BLOB
  template <class T>
  Statement& bind(int index, const std::optional<T>& v) {
    return v ? bind(index, *v) : bind_null(index);
  }

  bool step();  // true while a row is available; throws Error on failure
  void run();   // steps to completion
  void reset();

  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::optional<double> optional_real(int column) const;
  std::string text(int column) const;
  std::optional<std::string> optional_text(int column) const;
  std::string blob(int column) const;  // a BLOB's bytes ("" for NULL)

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Connection {
 public:
  explicit Connection(const std::string& path);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void exec(std::string_view script);  // statements without results
  Statement prepare(std::string_view text) { return Statement(db_, text); }
  std::int64_t last_insert_id() const;
  int changes() const;
  sqlite3* handle() { return db_; }
  // PRAGMA synchronous, set only when it changes (outside a transaction).
  void set_synchronous_full(bool full);

 private:
  sqlite3* db_ = nullptr;
  int synchronous_full_ = -1;  // unknown
};

// How a transaction's commit survives: `durable` fsyncs the WAL at commit (a power cut keeps
// it); `crash_safe` survives a killed process but may lose the last commits on a power cut —
// for claims and heartbeats, which a lease recovers anyway. A durable commit also makes every
// earlier one durable, since the WAL is synced up to it.
enum class Durability { durable, crash_safe };

// BEGIN IMMEDIATE … COMMIT, rolled back when destroyed uncommitted (an exception) and when
// the COMMIT itself fails (a full disk), so the connection is never left inside a transaction.
class Transaction {
 public:
  explicit Transaction(Connection& c, Durability d = Durability::durable);
  ~Transaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
  std::int64_t changes_before_ = 0;  // sqlite3_total_changes64 at BEGIN
};

}  // namespace dilatancy::service::sql
