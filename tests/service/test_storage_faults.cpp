// The database's storage failing (issue 15): its filesystem full while the server runs, and a
// truncated or corrupt file at start (server/API.md, "Storage errors").
//
// The disk-full test mounts a small tmpfs, so it needs root (CAP_SYS_ADMIN); it skips, saying
// so, without it. CI runs ctest as root.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"

namespace svc {
namespace {

namespace fs = std::filesystem;

// ---- a tmpfs of a few MiB -----------------------------------------------------------------

// Mounted in a mount namespace of this test process's own when it can make one, so the
// mount vanishes with the process even if a ctest timeout kills it; the children (the server)
// inherit the namespace. Unmounted on destruction, bounded: a lazy unmount if still busy.
class Tmpfs {
 public:
  // Empty: mounted. Otherwise why not (the test skips with it).
  static std::string mount_at(const std::string& path, const std::string& size, std::unique_ptr<Tmpfs>* out) {
    if (geteuid() != 0) return "needs root to mount a tmpfs (CI runs the tests as root)";
    std::error_code ec;
    fs::create_directories(path, ec);
    if (ec) return "cannot create " + path + ": " + ec.message();
    static const bool own_namespace = [] {
      if (unshare(CLONE_NEWNS) != 0) return false;
      // Mounts made here must not propagate back to the machine's namespace.
      return ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
    }();
    (void)own_namespace;
    const std::string options = "size=" + size + ",mode=0755";
    if (::mount("tmpfs", path.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) != 0)
      return "mount -t tmpfs -o " + options + " on " + path + " failed: " + std::strerror(errno) +
             " (no CAP_SYS_ADMIN in this container?)";
    out->reset(new Tmpfs(path));
    return "";
  }
  ~Tmpfs() {
    const bool gone = wait_until([&] { return ::umount2(path_.c_str(), 0) == 0 || errno != EBUSY; }, 5s, 50ms);
    if (!gone) ::umount2(path_.c_str(), MNT_DETACH);
  }
  const std::string& path() const { return path_; }

 private:
  explicit Tmpfs(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// Writes `path` until the filesystem has no block left (ENOSPC); the bytes written. Throws on
// any other error, or when the filesystem still takes data after `limit` bytes.
std::size_t fill_until_full(const std::string& path, std::size_t limit) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("open " + path + ": " + std::strerror(errno));
  std::vector<char> block(64 * 1024, 'x');
  std::size_t total = 0;
  std::size_t chunk = block.size();
  while (total < limit) {
    const ssize_t n = ::write(fd, block.data(), chunk);
    if (n > 0) {
      total += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == ENOSPC) {
      if (chunk == 1) break;  // not even one byte fits
      chunk = std::max<std::size_t>(1, chunk / 16);  // the last partial block too
      continue;
    }
    const int err = errno;
    ::close(fd);
    throw std::runtime_error("write " + path + ": " + std::strerror(err));
  }
  ::close(fd);
  if (total >= limit) throw std::runtime_error("the filesystem of " + path + " took " + std::to_string(total) + " bytes without filling");
  return total;
}

// ---- the database file, read directly ------------------------------------------------------

// One value of a query on a closed server's database, opened read-only.
std::string query_one(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw std::runtime_error("open " + db_path + ": " + msg);
  }
  sqlite3_stmt* st = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    const std::string msg = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error(sql + ": " + msg);
  }
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0))
    out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

// What of a sweep summary a failed write must leave as it was (progress and ETA move with
// time and heartbeats, which are writes too, so they are left out).
Json stable_view(const Json& sweeps) {
  Json out = Json::array();
  for (const Json& s : sweeps.at("sweeps"))
    out.push_back({{"id", s.at("id")}, {"name", s.at("name")}, {"priority", s.at("priority")},
                   {"created_at", s.at("created_at")}, {"spec", s.at("spec")}, {"counts", s.at("counts")},
                   {"total", s.at("total")}, {"reused", s.at("reused")}, {"state", s.at("state")}});
  return out;
}

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

class StorageFaults : public ServiceTest {
 protected:
  std::unique_ptr<Tmpfs> disk_;  // destroyed (unmounted) after TearDown reaped the server
};

// The filesystem fills while a worker runs a job: writes answer 503 naming the storage and
// write nothing, reads answer 200, the worker holds its result, and once space is freed the
// same server (no restart) takes writes again and the held result arrives, stored once.
TEST_F(StorageFaults, FullDiskAnswers503HoldsResultsAndRecovers) {
  if (const std::string why = Tmpfs::mount_at(dir_ / "disk", "4m", &disk_); !why.empty())
    GTEST_SKIP() << "disk-full test skipped: " << why;
  const std::string db = disk_->path() + "/db.sqlite";
  const std::string filler = disk_->path() + "/filler";

  // A short lease, which the disk stays full for longer than: the heartbeats it refuses must
  // not cost the worker its job.
  constexpr double kLeaseS = 3;
  Server& server = start_server({.workers = 0, .lease_s = kLeaseS}, db);
  Api& api = server.api();
  const Json first = submit(api, {{"name", "before-full"}, {"preset", "draft"}, {"params", medium_params()}});
  ASSERT_EQ(first.value("jobs", -1), 1) << first.dump();
  const long long sweep_id = first["id"];
  const long long job_id = sweep_jobs(api, sweep_id).at(0)["id"];
  // The run holds half-way until `release` exists (on the test's own disk, not the full one):
  // the disk fills while the job runs, and its result comes once the refused requests were
  // checked, however fast the engine is. No checkpoints: the hold would write one, a write to
  // the disk that this test fills.
  const std::string release = dir_ / "release";
  Child& worker = start_worker(server, "w-full", {"--max-backoff-s", "1", "--checkpoint-every-s", "0"},
                               hold_env(0.5, release));
  ASSERT_TRUE(wait_until([&] { return job(api, job_id).value("state", "") == "running" && holds_in(worker.log()) == 1; },
                         120s, 20ms))
      << job(api, job_id).dump().substr(0, 1000) << "\nworker log:\n" << tail(worker.log(), 20);

  // Full: the filler takes every block that is left.
  const auto full_since = Clock::now();
  const std::size_t filled = fill_until_full(filler, 64u << 20);
  ASSERT_GT(filled, 0u);
  const Json running = job(api, job_id);
  ASSERT_EQ(running.value("state", ""), "running") << running.dump().substr(0, 500);
  const Json sweeps_before = stable_view(api.get_ok("/api/sweeps"));

  // A write: 503, naming the storage, with Retry-After, and nothing of it stored.
  const Reply refused = api.post("/api/sweeps", {{"name", "while-full"}, {"preset", "draft"},
                                                 {"mu", {0.1, 0.5, 1.0}}, {"params", tiny_params()}});
  EXPECT_EQ(refused.status, 503) << refused.describe();
  ASSERT_TRUE(refused.is_json()) << refused.describe();
  EXPECT_EQ(refused.json.value("field", Json()), "storage") << refused.describe();
  const std::string message = refused.json.value("error", "");
  EXPECT_NE(message.find("storage full"), std::string::npos) << message;
  EXPECT_NE(message.find(db), std::string::npos) << "the message should name the database: " << message;
  EXPECT_FALSE(refused.header("Retry-After").empty()) << "a 503 without Retry-After";
  // Another write the same way: a priority change.
  const Reply patch = api.patch("/api/sweeps/" + std::to_string(sweep_id), {{"priority", 7}});
  EXPECT_EQ(patch.status, 503) << patch.describe();
  EXPECT_EQ(patch.is_json() ? patch.json.value("field", Json()) : Json(), "storage") << patch.describe();

  // Reads go on, and see exactly what was there.
  EXPECT_EQ(stable_view(api.get_ok("/api/sweeps")), sweeps_before);
  EXPECT_EQ(api.get("/api/health").status, 200);
  EXPECT_EQ(api.get("/api/sweeps/" + std::to_string(sweep_id)).status, 200);
  EXPECT_EQ(api.get("/api/sweeps/" + std::to_string(sweep_id) + "/jobs").status, 200);
  EXPECT_EQ(api.get("/api/results").status, 200);
  EXPECT_EQ(api.get("/api/results.csv").status, 200);
  EXPECT_EQ(api.get("/api/presets").status, 200);

  // The job finishes; its result is refused (503) and held: retried, not dropped.
  create_file(release);
  ASSERT_TRUE(wait_until([&] { return count(worker.log(), "result of job " + std::to_string(job_id) + " failed (HTTP 503") >= 2; },
                         90s, 100ms))
      << "the worker's result was not refused twice with 503; worker log:\n" << tail(worker.log(), 20);
  EXPECT_EQ(worker.log().find("dropped"), std::string::npos) << tail(worker.log(), 20);
  EXPECT_TRUE(worker.running());
  EXPECT_EQ(job(api, job_id).value("state", ""), "running");
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 0);
  EXPECT_EQ(stable_view(api.get_ok("/api/sweeps")), sweeps_before);
  EXPECT_NE(server.proc().log().find("storage full"), std::string::npos) << tail(server.proc().log(), 10);
  // Full for longer than a lease: still the worker's.
  std::this_thread::sleep_until(full_since + std::chrono::milliseconds(static_cast<int>((kLeaseS + 1) * 1000)));
  EXPECT_EQ(job(api, job_id).value("state", ""), "running");

  // Space comes back: the same server process takes writes again, the held result arrives,
  // and the job goes from running to done, never back to the queue on a lease it could not renew.
  ASSERT_TRUE(fs::remove(filler));
  std::set<std::string> states;
  ASSERT_TRUE(wait_until([&] {
    const std::string state = job(api, job_id).value("state", "");
    states.insert(state);
    return state == "done";
  }, 60s, 20ms)) << tail(worker.log(), 10);
  EXPECT_EQ(states, (std::set<std::string>{"running", "done"}));
  const Json done = wait_sweep_state(api, sweep_id, "done", 10s);
  EXPECT_EQ(done["counts"].value("done", -1), 1) << done.dump();
  const Json j = job(api, job_id);
  EXPECT_EQ(j.value("attempts", -1), 1) << "the job ran again: " << j.dump().substr(0, 1000);
  EXPECT_EQ(j.value("worker_id", ""), "w-full");
  // The server commits the result before its answer reaches the worker, which logs then.
  EXPECT_TRUE(wait_until([&] {
    return worker.log().find("result of job " + std::to_string(job_id) + " delivered after") != std::string::npos;
  }, 60s)) << tail(worker.log(), 20);
  EXPECT_EQ(api.get_ok("/api/results").value("total", -1), 1);
  const Json second = submit(api, {{"name", "after-full"}, {"preset", "draft"}, {"params", tiny_params()}});
  // The refused sweep left nothing behind, not even a used id.
  EXPECT_EQ(second.value("id", -1LL), sweep_id + 1) << second.dump();
  EXPECT_EQ(api.get_ok("/api/sweeps")["sweeps"].size(), 2u);
  EXPECT_TRUE(server.proc().running());
  EXPECT_NE(server.proc().log().find("accepts writes again"), std::string::npos) << tail(server.proc().log(), 10);
  wait_sweep_state(api, second["id"], "done", 60s);

  // And the file is whole: stop the server (it checkpoints and closes), check it directly.
  worker.signal(SIGTERM);
  EXPECT_TRUE(worker.wait(10s));
  server.proc().signal(SIGTERM);
  const auto status = server.proc().wait(15s);
  ASSERT_TRUE(status) << "the server did not stop";
  EXPECT_EQ(describe_status(*status), "exited 0") << tail(server.proc().log(), 10);
  EXPECT_EQ(query_one(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(query_one(db, "SELECT COUNT(*) FROM sweeps"), "2");
  EXPECT_EQ(query_one(db, "SELECT COUNT(*) FROM results"), "2");
  EXPECT_EQ(query_one(db, "SELECT COUNT(*) FROM jobs WHERE state = 'done'"), "2");
}

// ---- a damaged file at start ---------------------------------------------------------------

// A database the real server wrote: a few sweeps (a few hundred jobs, so many pages), stopped
// with SIGTERM so that everything is checkpointed into the main file.
std::string make_real_database(const std::function<Server&()>& start, const std::string& path) {
  Server& server = start();
  for (int k = 0; k < 3; ++k)
    submit(server.api(), {{"name", "real-" + std::to_string(k)}, {"preset", "draft"},
                          {"pressure", {{"log", {1e-4, 1e-2, 10}}}},
                          {"gamma", {{"log", {1e-3, 1e-1, 10}}}},
                          {"params", tiny_params()}});
  server.proc().signal(SIGTERM);
  const auto status = server.proc().wait(15s);
  if (!status || describe_status(*status) != "exited 0")
    throw std::runtime_error("the server did not stop cleanly: " + tail(server.proc().log(), 10));
  if (fs::exists(path + "-wal")) throw std::runtime_error(path + "-wal is left: the copy would not be whole");
  return read_file(path);
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

struct Refusal {
  std::string status, log;
};

Refusal wait_refused(Child& server) {
  const auto status = server.wait(30s);
  if (!status) throw std::runtime_error("the server did not exit on a damaged database; log:\n" + tail(server.log(), 10));
  return {describe_status(*status), server.log()};
}

class DamagedDatabase : public StorageFaults {
 protected:
  Child& spawn(const std::string& db, const std::string& tag) {
    return spawn_server_raw({"--db", db, "--port", "0", "--workers", "0", "--quiet"}, tag);
  }
};

TEST_F(DamagedDatabase, TruncatedOrCorruptFileIsRefusedAndLeftAsItIs) {
  const std::string original_path = dir_ / "real.sqlite";
  const std::string real = make_real_database([&]() -> Server& { return start_server({}, original_path); },
                                              original_path);
  ASSERT_GE(real.size(), 64u * 1024) << "the real database is too small to truncate meaningfully";

  struct Case {
    std::string name, bytes, expect;
  };
  std::mt19937 rng(15);
  std::string garbage(64 * 1024, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  std::string scribbled = real;  // the header intact, pages in the middle overwritten
  for (std::size_t i = real.size() / 3; i < real.size() / 3 + 16 * 1024; ++i) scribbled[i] = static_cast<char>(rng());
  const std::vector<Case> cases = {
      {"truncated", real.substr(0, real.size() / 2), "truncated (database disk image is malformed)"},
      {"truncated-header", real.substr(0, 50), "is damaged or truncated (database disk image is malformed)"},
      {"garbage", garbage, "is not an SQLite database (file is not a database"},
      {"scribbled", scribbled, "database disk image is malformed"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string db = dir_ / (c.name + ".sqlite");
    write_bytes(db, c.bytes);
    const Refusal r = wait_refused(spawn(db, "server-" + c.name));
    EXPECT_NE(r.status, "exited 0") << r.log;
    EXPECT_TRUE(r.status.rfind("exited ", 0) == 0) << r.status << "\n" << r.log;  // an exit, not a crash
    EXPECT_NE(r.log.find(db), std::string::npos) << "the message should name the file:\n" << r.log;
    EXPECT_NE(r.log.find(c.expect), std::string::npos) << r.log;
    EXPECT_NE(r.log.find("refusing to start on it, and leaving it as it is"), std::string::npos) << r.log;
    EXPECT_EQ(r.log.find("listening"), std::string::npos) << r.log;
    EXPECT_TRUE(read_file(db) == c.bytes) << c.name << ": the file changed";
    EXPECT_FALSE(fs::exists(db + "-journal")) << "a journal was created";
  }
  // The real one still opens, with everything in it.
  Server& again = start_server({}, original_path);
  EXPECT_EQ(again.api().get_ok("/api/sweeps")["sweeps"].size(), 3u);
}

// A zero-length file is what SQLite itself creates before its first write: nothing to lose,
// so it becomes a new database, with a notice on stderr.
TEST_F(DamagedDatabase, ZeroLengthFileBecomesANewDatabase) {
  const std::string db = dir_ / "empty.sqlite";
  write_bytes(db, "");
  Server& server = start_server({}, db);
  EXPECT_NE(server.proc().log().find(db + " is empty (0 bytes): starting a new database in it"), std::string::npos)
      << server.proc().log();
  submit(server.api(), {{"name", "in-empty"}, {"preset", "draft"}, {"params", tiny_params()}});
  EXPECT_EQ(server.api().get_ok("/api/sweeps")["sweeps"].size(), 1u);
}

}  // namespace
}  // namespace svc
