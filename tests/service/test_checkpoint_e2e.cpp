// Checkpoints through the service (issue 16; API.md "Checkpoints"): workers upload one every
// --checkpoint-every-s; a worker SIGKILLed at about 60 % of a job leaves it to the next attempt,
// which starts from the latest checkpoint (its progress says so) and ends with the result of
// the uninterrupted run; a pilot whose time budget runs out checkpoints and releases the job;
// uploads are checked (damaged, other parameters) and a damaged stored checkpoint is refused by
// the worker, which then starts from zero.
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <algorithm>
#include <fstream>

#include "harness.hpp"

namespace svc {
namespace {

// 400 disks, 5 cycles of 80000 steps (a few seconds a job on one core). How long it takes
// decides nothing: the tests hold a worker's run where they need it (the test hooks,
// dilatancy/test_hooks.hpp) rather than count on it being slow.
Json job_params() {
  return {{"n", 400}, {"frequency", 2.5e-4}, {"transient_cycles", 2}, {"measured_cycles", 3},
          {"samples_per_cycle", 10}, {"growth_steps", 1000}};
}

// The position a worker's log says its run is held at ("test hold: held at <position> (...").
std::string held_position(const std::string& log) {
  const std::string key = "test hold: held at ";
  const std::size_t at = log.find(key);
  if (at == std::string::npos) return "";
  const std::size_t end = log.find(" (fraction", at);
  return end == std::string::npos ? "" : log.substr(at + key.size(), end - at - key.size());
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Base64 (RFC 4648), as the worker sends a checkpoint.
std::string base64(const std::string& bytes) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += a[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += a[(v >> 18) & 63];
    out += a[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? a[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

class Checkpoints : public ServiceTest {
 protected:
  // The uninterrupted run of the job's parameters by dilatancy-run: its result JSON.
  Json uninterrupted(const Json& params, const std::string& tag) {
    write_file(dir_ / (tag + ".scene.json"), Json{{"protocol", params}}.dump());
    Child run(tag, {DILATANCY_RUN_BIN, "--quiet", "--scene", dir_ / (tag + ".scene.json"), "--output",
                    dir_ / (tag + ".json")},
              dir_ / (tag + ".log"));
    const auto status = run.wait(180s);
    if (!status || !WIFEXITED(*status) || WEXITSTATUS(*status) != 0)
      throw std::runtime_error("dilatancy-run failed: " + run.log());
    return Json::parse(read_file(dir_ / (tag + ".json")));
  }

  // A checkpoint file of `params` written by dilatancy-run (its last, near the end). One is written
  // at 90 % of the run whatever its speed: a hold there (released at once: /dev/null exists)
  // writes one first.
  std::string checkpoint_of(const Json& params, const std::string& tag) {
    write_file(dir_ / (tag + ".scene.json"), Json{{"protocol", params}}.dump());
    Child run(tag, {DILATANCY_RUN_BIN, "--quiet", "--scene", dir_ / (tag + ".scene.json"), "--output",
                    dir_ / (tag + ".json"), "--checkpoint", dir_ / (tag + ".ck"), "--checkpoint-every", "0.001"},
              dir_ / (tag + ".log"), {"DILATANCY_TEST_HOLD_AT=0.9", "DILATANCY_TEST_HOLD_RELEASE=/dev/null"});
    const auto status = run.wait(120s);
    if (!status || !WIFEXITED(*status) || WEXITSTATUS(*status) != 0)
      throw std::runtime_error("dilatancy-run --checkpoint failed: " + run.log());
    return read_file(dir_ / (tag + ".ck"));
  }

  static void expect_same_result(Json a, Json b) {
    ASSERT_TRUE(a.is_object() && b.is_object()) << a.dump().substr(0, 300) << " / " << b.dump().substr(0, 300);
    a.erase("wall_time_s");
    b.erase("wall_time_s");
    EXPECT_TRUE(a == b) << "results differ; delta_phi " << a["delta_phi"] << " vs " << b["delta_phi"];
    EXPECT_EQ(a.dump(), b.dump());
  }
};

TEST_F(Checkpoints, WorkerKilledAtSixtyPercentResumesFromItsCheckpoint) {
  Server& server = start_server({.workers = 0, .lease_s = 2});
  Api& api = server.api();
  const Json answer = submit(api, {{"name", "ckpt-kill"}, {"preset", "draft"}, {"params", job_params()}});
  const long long sweep_id = answer["id"];
  const long long job_id = sweep_jobs(api, sweep_id).at(0)["id"];
  const std::string path = "/api/jobs/" + std::to_string(job_id);

  // Held at 60 % of its run after a checkpoint there, until killed: the kill comes while it
  // runs however fast the engine is.
  Child& first = start_worker(server, "w-first", {"--checkpoint-every-s", "0.3"}, {"DILATANCY_TEST_HOLD_AT=0.6"});
  Json seen;
  std::string held;
  ASSERT_TRUE(wait_until([&] {
    seen = api.get_ok(path);
    held = held_position(first.log());
    const Json& p = seen["progress"];
    return seen["state"] == "running" && !held.empty() && seen["checkpoint"].is_object() &&
           seen["checkpoint"].value("position", "") == held && p.is_object() &&
           finite_number(p.value("fraction", Json())) && p["fraction"].get<double>() >= 0.6;
  }, 120s, 20ms)) << "never held with the hold's checkpoint uploaded; last: " << seen.dump().substr(0, 1500)
                  << "\nworker log:\n" << first.log();
  first.signal(SIGKILL);
  ASSERT_TRUE(first.wait(5s)) << "the worker did not die";
  const Json at_kill = api.get_ok(path);
  ASSERT_EQ(at_kill.value("state", ""), "running") << at_kill.dump().substr(0, 1000);
  const Json ck = at_kill["checkpoint"];
  ASSERT_TRUE(ck.is_object()) << at_kill.dump().substr(0, 1000);
  EXPECT_EQ(ck.value("phase", ""), "shear") << ck.dump();
  EXPECT_EQ(ck.value("worker_id", ""), "w-first");
  EXPECT_GT(ck.value("bytes", 0), 10000) << ck.dump();
  EXPECT_EQ(ck.value("url", ""), "/api/worker/jobs/" + std::to_string(job_id) + "/checkpoint");
  std::printf("[info] killed while held at %s (fraction %.3f); the checkpoint: %s\n", held.c_str(),
              seen["progress"].value("fraction", 0.0), ck.value("position", "").c_str());

  // The lease runs out; the next worker claims the job with the checkpoint and goes on from it.
  Child& second = start_worker(server, "w-second", {"--checkpoint-every-s", "0.3"});
  Json resumed_from;
  ASSERT_TRUE(wait_until([&] {
    const Json j = api.get_ok(path);
    if (j["progress"].is_object() && j["progress"].contains("resumed_from")) resumed_from = j["progress"]["resumed_from"];
    return j.value("state", "") == "done";
  }, 120s, 20ms)) << second.log();
  ASSERT_TRUE(resumed_from.is_object()) << "the second attempt's progress never said it resumed; log:\n" << second.log();
  EXPECT_GE(resumed_from.value("step", 0LL), ck.value("step", 0LL)) << resumed_from.dump() << " vs " << ck.dump();
  EXPECT_NE(resumed_from.value("position", "").find("shear, cycle"), std::string::npos) << resumed_from.dump();
  EXPECT_NE(second.log().find("resuming from its checkpoint (shear, cycle"), std::string::npos) << second.log();

  const Json j = api.get_ok(path);
  EXPECT_EQ(j.value("attempts", -1), 2) << j.dump().substr(0, 800);
  EXPECT_EQ(j["provenance"].value("worker_id", ""), "w-second");
  EXPECT_TRUE(j["checkpoint"].is_null()) << "a done job keeps no checkpoint: " << j["checkpoint"].dump();
  EXPECT_EQ(api.get("/api/worker/jobs/" + std::to_string(job_id) + "/checkpoint").status, 404);
  expect_same_result(j["result"], uninterrupted(j["params"], "uninterrupted"));
}

// Uploads are checked before they are kept: a non-checkpoint, a damaged one and one of other
// parameters answer 400 naming "checkpoint" and the reason; only the current hold may upload;
// the next claim of the released job names the checkpoint, whose file comes back byte for byte.
TEST_F(Checkpoints, UploadsAreCheckedAndTheNextClaimGetsTheCheckpoint) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const std::string version = api.get_ok("/api/health")["engine"]["version"];
  Json params = tiny_params();
  const Json answer = submit(api, {{"name", "ckpt-upload"}, {"preset", "draft"}, {"params", params}});
  const long long job_id = sweep_jobs(api, answer["id"]).at(0)["id"];
  const Json full_params = api.get_ok("/api/jobs/" + std::to_string(job_id))["params"];
  const std::string good = checkpoint_of(full_params, "good");
  Json other = full_params;
  other["mu"] = 0.25;
  const std::string foreign = checkpoint_of(other, "other");

  const Json claim_body = {{"worker_id", "fake"}, {"host", "h"}, {"engine_version", version}};
  Reply r = api.post("/api/worker/claim", claim_body);
  ASSERT_EQ(r.status, 200) << r.describe();
  ASSERT_FALSE(r.json.contains("checkpoint")) << "a first claim has none: " << r.json.dump();
  const Json attempt = r.json["job"]["attempt"];
  const std::string route = "/api/worker/jobs/" + std::to_string(job_id) + "/checkpoint";
  auto upload = [&](const std::string& base64, const std::string& worker = "fake") {
    return api.post(route, {{"worker_id", worker}, {"attempt", attempt}, {"checkpoint", base64}});
  };
  const auto b64 = base64;
  auto expect_refused = [&](const Reply& reply, const std::string& words) {
    EXPECT_EQ(reply.status, 400) << reply.describe();
    EXPECT_EQ(reply.json.value("field", ""), "checkpoint") << reply.describe();
    EXPECT_NE(reply.json.value("error", "").find(words), std::string::npos) << reply.describe();
    std::printf("[info] refused: %s\n", reply.json.value("error", "").c_str());
  };
  expect_refused(upload("not base64!"), "not base64");
  expect_refused(upload(b64("just some bytes, no checkpoint")), "not a dilatancy checkpoint");
  std::string damaged = good;
  damaged[damaged.size() / 2] ^= 0x10;
  expect_refused(upload(b64(damaged)), "checksum mismatch");
  expect_refused(upload(b64(good.substr(0, good.size() - 8))), "truncated");
  expect_refused(upload(b64(foreign)), "made with other parameters: mu = 0.25 in the checkpoint");
  r = api.post(route, {{"worker_id", "fake"}, {"attempt", attempt}});
  EXPECT_EQ(r.status, 400) << r.describe();
  EXPECT_EQ(r.json.value("field", ""), "checkpoint") << r.describe();
  EXPECT_EQ(api.get(route).status, 404) << "nothing was kept";

  // Another worker's upload is not kept; the holder's is.
  r = upload(b64(good), "intruder");
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", true), false) << r.describe();
  r = upload(b64(good));
  ASSERT_EQ(r.status, 200) << r.describe();
  EXPECT_EQ(r.json.value("stored", false), true) << r.describe();
  const Json j = api.get_ok("/api/jobs/" + std::to_string(job_id));
  ASSERT_TRUE(j["checkpoint"].is_object()) << j.dump().substr(0, 800);
  EXPECT_EQ(j["checkpoint"].value("bytes", 0), static_cast<long long>(good.size()));
  EXPECT_EQ(j["checkpoint"].value("engine_version", ""), version);
  const Reply file = api.get(route);
  ASSERT_EQ(file.status, 200);
  EXPECT_EQ(file.header("Content-Type"), "application/octet-stream");
  EXPECT_TRUE(file.body == good) << "the file differs from the upload";

  // Released, the job's next claim names the checkpoint.
  r = api.post("/api/worker/jobs/" + std::to_string(job_id) + "/release", {{"worker_id", "fake"}, {"attempt", attempt}});
  ASSERT_EQ(r.status, 200) << r.describe();
  r = api.post("/api/worker/claim", claim_body);
  ASSERT_EQ(r.status, 200) << r.describe();
  ASSERT_TRUE(r.json.contains("checkpoint")) << r.json.dump();
  EXPECT_EQ(r.json["checkpoint"].value("url", ""), route);
  EXPECT_EQ(r.json["checkpoint"].value("step", -1LL), j["checkpoint"].value("step", -2LL));
  // A checkpointing pilot takes a job it cannot finish, given a few seconds; not with less.
  EXPECT_EQ(api.post("/api/worker/claim", {{"worker_id", "p"}, {"host", "h"}, {"engine_version", version},
                                           {"remaining_s", 1.5}, {"checkpoints", true}}).status, 204);
  r = api.post("/api/worker/claim", {{"worker_id", "p"}, {"host", "h"}, {"engine_version", version},
                                     {"remaining_s", 1}, {"checkpoints", "yes"}});
  EXPECT_EQ(r.status, 400) << r.describe();
}

// A damaged checkpoint in the database (written behind the server's back): the worker refuses
// it with the reason, says so in its log and its progress, and runs the job from zero to the
// uninterrupted result.
TEST_F(Checkpoints, ADamagedStoredCheckpointIsRefusedAndTheJobStartsFromZero) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  const std::string version = api.get_ok("/api/health")["engine"]["version"];
  const Json answer = submit(api, {{"name", "ckpt-damaged"}, {"preset", "draft"}, {"params", tiny_params()}});
  const long long job_id = sweep_jobs(api, answer["id"]).at(0)["id"];
  const Json params = api.get_ok("/api/jobs/" + std::to_string(job_id))["params"];
  const std::string good = checkpoint_of(params, "good");
  Reply r = api.post("/api/worker/claim", {{"worker_id", "fake"}, {"host", "h"}, {"engine_version", version}});
  ASSERT_EQ(r.status, 200) << r.describe();
  const Json attempt = r.json["job"]["attempt"];
  const std::string job_route = "/api/worker/jobs/" + std::to_string(job_id);
  const std::string b64 = base64(good);
  r = api.post(job_route + "/checkpoint", {{"worker_id", "fake"}, {"attempt", attempt}, {"checkpoint", b64}});
  ASSERT_EQ(r.status, 200) << r.describe();
  ASSERT_EQ(r.json.value("stored", false), true) << r.describe();
  r = api.post(job_route + "/release", {{"worker_id", "fake"}, {"attempt", attempt}});
  ASSERT_EQ(r.status, 200) << r.describe();

  // One byte flipped in the stored file.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_path().c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  char* err = nullptr;
  const std::string sql = "UPDATE checkpoints SET data = substr(data, 1, 99) || x'ff' || substr(data, 101) WHERE job_id = " +
                          std::to_string(job_id);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  ASSERT_EQ(sqlite3_changes(db), 1);
  sqlite3_close(db);
  ASSERT_NE(api.get(job_route + "/checkpoint").body, good);

  Child& worker = start_worker(server, "w-zero");
  wait_sweep_state(api, answer["id"], "done", 120s);
  EXPECT_NE(worker.log().find("checkpoint refused (checksum mismatch"), std::string::npos) << worker.log();
  EXPECT_NE(worker.log().find("starting from zero"), std::string::npos) << worker.log();
  const Json j = api.get_ok("/api/jobs/" + std::to_string(job_id));
  expect_same_result(j["result"], uninterrupted(params, "uninterrupted"));
}

// A pilot whose time budget ends before its job does: it claims the job all the same, and
// shortly before its budget ends checkpoints it and releases it (the attempt uncounted); the
// next pilot goes on from there, and so on, until one finishes it with the uninterrupted result.
TEST_F(Checkpoints, APilotOutOfTimeHandsItsJobOnAndTheResultIsTheUninterruptedOne) {
  Server& server = start_server({.workers = 0});
  Api& api = server.api();
  Json params = job_params();
  params["frequency"] = 1.25e-4;  // twice as long
  const Json answer = submit(api, {{"name", "ckpt-pilot"}, {"preset", "draft"}, {"params", params}});
  const long long sweep_id = answer["id"];
  const long long job_id = sweep_jobs(api, sweep_id).at(0)["id"];
  const std::string path = "/api/jobs/" + std::to_string(job_id);
  // The budget from the uninterrupted run's time here, so that it takes a few pilots on any
  // machine: each works its budget less 1 s (the hand-off margin), about a third of the job.
  const Json whole = uninterrupted(api.get_ok(path)["params"], "uninterrupted");
  const double budget = std::clamp(1.0 + whole.value("wall_time_s", 3.0) / 3, 2.5, 10.0);
  std::printf("[info] the job takes %.2f s uninterrupted; pilots of %.2f s\n", whole.value("wall_time_s", 0.0), budget);
  long long last_step = 0;
  int pilots = 0;
  for (; pilots < 12 && api.get_ok(path).value("state", "") != "done"; ++pilots) {
    // The first pilot holds at a third of the run until its budget ends (the hand-off's final
    // checkpoint ends a hold), so that at least one hand-off happens however fast the engine.
    std::vector<std::string> env;
    if (pilots == 0) env.push_back("DILATANCY_TEST_HOLD_AT=0.3");
    Child& pilot = start_worker(server, "pilot-" + std::to_string(pilots),
                                {"--time-budget-s", std::to_string(budget), "--exit-when-idle", "--checkpoint-every-s", "100"},
                                env);
    const auto status = pilot.wait(60s);
    ASSERT_TRUE(status) << "the pilot did not exit: " << pilot.log();
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << describe_status(*status) << pilot.log();
    const Json j = api.get_ok(path);
    if (j.value("state", "") == "done") {
      std::printf("[info] pilot %d finished the job\n", pilots);
      break;
    }
    EXPECT_EQ(j.value("state", ""), "queued") << j.dump().substr(0, 600);
    EXPECT_EQ(j.value("attempts", -1), 0) << "a hand-off does not count as an attempt";
    ASSERT_TRUE(j["checkpoint"].is_object()) << "pilot " << pilots << " left no checkpoint: " << pilot.log();
    const long long step = j["checkpoint"].value("step", 0LL);
    EXPECT_GT(step, last_step) << "pilot " << pilots << " made no progress";
    last_step = step;
    EXPECT_NE(pilot.log().find("checkpointed; releasing it"), std::string::npos) << pilot.log();
    if (pilots > 0) {
      EXPECT_NE(pilot.log().find("resuming from its checkpoint"), std::string::npos) << pilot.log();
    }
    std::printf("[info] pilot %d handed the job on at %s\n", pilots, j["checkpoint"].value("position", "").c_str());
  }
  const Json j = api.get_ok(path);
  ASSERT_EQ(j.value("state", ""), "done") << j.dump().substr(0, 600);
  EXPECT_GE(pilots, 1) << "one pilot finished the job alone";
  expect_same_result(j["result"], whole);
}

}  // namespace
}  // namespace svc
