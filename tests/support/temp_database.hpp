#pragma once
// A fresh directory under /tmp for a test's SQLite file, removed with everything in it when the
// test ends (the store tests: test_refinement_store, test_result_fields).
#include <cstdlib>
#include <filesystem>
#include <string>

namespace dilatancy::testing {

struct TempDatabase {
  std::filesystem::path dir;
  TempDatabase() {
    char pattern[] = "/tmp/dilatancy-store-XXXXXX";
    dir = mkdtemp(pattern);
  }
  ~TempDatabase() { std::filesystem::remove_all(dir); }
  TempDatabase(const TempDatabase&) = delete;
  TempDatabase& operator=(const TempDatabase&) = delete;
  std::string db() const { return (dir / "db.sqlite").string(); }
};

}  // namespace dilatancy::testing
