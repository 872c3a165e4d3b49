#pragma once
// A thin RAII layer over SQLite's C API: a connection and prepared statements with typed
// binds. Used by the store only; nothing else in the service sees SQL.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace dilatancy::service::sql {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

// BEGIN IMMEDIATE … COMMIT, rolled back when destroyed uncommitted (an exception).
class Transaction {
 public:
  explicit Transaction(Connection& c, Durability d = Durability::durable);
  ~Transaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace dilatancy::service::sql
