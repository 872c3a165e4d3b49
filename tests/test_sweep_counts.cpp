// One server for a whole cluster (issue 33), the store's part: the counts kept per sweep and
// state by migration 008's triggers agree with a full count after every kind of change a job
// goes through; results arriving together share one commit (group_commit.hpp), each returning
// only once its commit is done, a failed commit failing every write of it and no other.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "group_commit.hpp"
#include "sqlite.hpp"
#include "store.hpp"
#include "temp_database.hpp"

namespace dilatancy::service {
namespace {

using Counts = std::map<std::tuple<long long, std::string>, std::tuple<long long, long long, long long>>;

// sweep_counts, and the same from a full count of the jobs, read through a second connection.
std::pair<Counts, Counts> kept_and_full(const std::string& db) {
  sql::Connection c(db);
  Counts kept, full;
  auto k = c.prepare("SELECT sweep_id, state, jobs, reused, estimated FROM sweep_counts WHERE jobs <> 0");
  while (k.step()) kept[{k.integer(0), k.text(1)}] = {k.integer(2), k.integer(3), k.integer(4)};
  auto f = c.prepare("SELECT sweep_id, state, COUNT(*), SUM(reused), COUNT(estimated_s) FROM jobs GROUP BY sweep_id, state");
  while (f.step()) full[{f.integer(0), f.text(1)}] = {f.integer(2), f.integer(3), f.integer(4)};
  return {kept, full};
}

std::vector<NewJob> jobs(int n, double estimated_s) {
  std::vector<NewJob> out;
  for (int k = 0; k < n; ++k) {
    NewJob j;
    j.identity = "identity-" + std::to_string(k);
    j.params_json = "{}";
    j.gamma = 0.01 * (k + 1);
    j.pressure = 1e-3;
    j.mu = 0.5;
    j.seed = 1;
    j.estimated_s = estimated_s;
    out.push_back(j);
  }
  return out;
}

ResultRecord result_row() {
  ResultRecord r;
  r.result_json = "{}";
  r.engine_version = r.git_commit = r.build_type = r.host = r.worker_id = "test";
  return r;
}

std::optional<Claim> claim(Store& store, const std::string& worker, double now = 1000) {
  ClaimRequest q;
  q.worker_id = worker;
  q.host = "host";
  return store.claim(q, 30, now);
}

#define EXPECT_COUNTS_AGREE(db, when)                          \
  do {                                                         \
    const auto [kept, full] = kept_and_full(db);               \
    EXPECT_EQ(kept, full) << "after " << (when);               \
  } while (0)

TEST(SweepCounts, KeptCountsAgreeWithAFullCountThroughEveryChange) {
  testing::TempDatabase tmp;
  Store store(tmp.db());
  const Id a = store.create_sweep("a", 0, "{}", jobs(8, 5.0), 3, 1000, 5.0, false, {}, "", "[]", nullptr).id;
  EXPECT_COUNTS_AGREE(tmp.db(), "a sweep's creation");
  std::vector<Claim> held;
  for (int k = 0; k < 6; ++k) held.push_back(*claim(store, "w" + std::to_string(k)));
  EXPECT_COUNTS_AGREE(tmp.db(), "claims");
  bool duplicate = false, found = false;
  store.store_result(held[0].job_id, result_row(), 1001, &duplicate, &found);
  store.store_result(held[1].job_id, result_row(), 1001, &duplicate, &found);
  EXPECT_COUNTS_AGREE(tmp.db(), "results");
  store.fail({held[2].job_id, "w2", held[2].attempt}, "boom", true, 1002);   // back to the queue
  store.fail({held[3].job_id, "w3", held[3].attempt}, "boom", false, 1002);  // final
  store.release({held[4].job_id, "w4", held[4].attempt});
  EXPECT_COUNTS_AGREE(tmp.db(), "failures and a release");
  store.expire_leases(5000);  // w5's lease ran out
  EXPECT_COUNTS_AGREE(tmp.db(), "an expired lease");
  store.set_estimate(held[5].job_id, 7.5);
  EXPECT_COUNTS_AGREE(tmp.db(), "a new estimate");
  // A second sweep of the same identities: the two stored results are reused (done at once).
  const Id b = store.create_sweep("b", 0, "{}", jobs(4, 5.0), 3, 1003, 5.0, false, {}, "", "[]", nullptr).id;
  EXPECT_COUNTS_AGREE(tmp.db(), "a sweep reusing results");
  EXPECT_GT(store.sweep(b, 1003)->jobs.reused, 0);
  // A result that answers jobs of both sweeps at once.
  const auto both = *claim(store, "w9");
  store.store_result(both.job_id, result_row(), 1004, &duplicate, &found);
  EXPECT_COUNTS_AGREE(tmp.db(), "a result for two sweeps");
  EXPECT_EQ(store.retry_sweep(a), 1);
  EXPECT_COUNTS_AGREE(tmp.db(), "a retry");
  EXPECT_GT(store.cancel_sweep(a, 1005), 0);
  EXPECT_COUNTS_AGREE(tmp.db(), "a cancel");
  // And the summary and the job pages read them.
  const auto sa = store.sweep(a, 1006);
  ASSERT_TRUE(sa);
  EXPECT_EQ(sa->jobs.counts.total(), 8);
  EXPECT_EQ(store.sweep_jobs(a, JobState::cancelled, 2, 0).total, sa->jobs.counts.of(JobState::cancelled));
  EXPECT_EQ(store.sweep_jobs(a, std::nullopt, 2, 0).total, 8);
}

// A database from before migration 008: the counts are filled from its jobs when it opens.
TEST(SweepCounts, AnOlderDatabaseGetsItsCountsAtOpen) {
  testing::TempDatabase tmp;
  {
    Store store(tmp.db());
    store.create_sweep("a", 0, "{}", jobs(5, 2.0), 3, 1000, 2.0, false, {}, "", "[]", nullptr);
    claim(store, "w");
  }
  {
    sql::Connection c(tmp.db());  // back to version 7: no counts table, no triggers
    c.exec("DROP TABLE sweep_counts");
    for (const char* t : {"update", "delete"}) c.exec(std::string("DROP TRIGGER sweep_counts_") + t);
    c.exec("DELETE FROM schema_migrations WHERE version = 8");
    c.exec("CREATE INDEX jobs_by_sweep ON jobs (sweep_id, state, reused)");
    c.exec("DROP INDEX jobs_by_sweep_estimate");
    c.exec("DROP INDEX jobs_by_sweep_id");
    c.exec("DROP INDEX jobs_by_sweep_point");
  }
  Store store(tmp.db());
  EXPECT_COUNTS_AGREE(tmp.db(), "migrating an older database");
  EXPECT_EQ(store.sweep(1, 1000)->jobs.counts.of(JobState::running), 1);
  EXPECT_EQ(store.sweep(1, 1000)->jobs.counts.of(JobState::queued), 4);
}

// Four writers, the first one's commit held until the three others are queued behind it: two
// commits for four writes, and none of the three returned before its commit ran.
TEST(GroupCommit, WritesArrivingDuringACommitShareTheNextOne) {
  struct Write {
    int value = 0;
    bool committed = false;
  };
  GroupCommit<Write>* self = nullptr;
  std::vector<std::size_t> sizes;
  std::atomic<bool> entered{false};
  GroupCommit<Write> group([&](const std::vector<Write*>& batch) {
    if (sizes.empty()) {
      entered = true;
      while (self->waiting() < 3) std::this_thread::yield();
    }
    sizes.push_back(batch.size());
    for (Write* w : batch) w->committed = true;
  });
  self = &group;
  Write first{1}, others[3] = {{2}, {3}, {4}};
  std::atomic<int> returned_uncommitted{0};
  std::thread leader([&] { group.submit(first); });
  while (!entered) std::this_thread::yield();  // the leader is inside its commit
  std::vector<std::thread> followers;
  for (Write& w : others)
    followers.emplace_back([&] {
      group.submit(w);
      if (!w.committed) ++returned_uncommitted;
    });
  leader.join();
  for (auto& t : followers) t.join();
  EXPECT_EQ(group.batches(), 2u);
  EXPECT_EQ(group.written(), 4u);
  ASSERT_EQ(sizes.size(), 2u);
  EXPECT_EQ(sizes[0], 1u);
  EXPECT_EQ(sizes[1], 3u);
  EXPECT_EQ(returned_uncommitted.load(), 0);
}

TEST(GroupCommit, AFailedCommitFailsEveryWriteOfItAndNoOther) {
  struct Write {
    bool poison = false;
  };
  GroupCommit<Write> group([](const std::vector<Write*>& batch) {
    for (Write* w : batch)
      if (w->poison) throw std::runtime_error("disk full");
  });
  Write good, bad{true};
  EXPECT_THROW(group.submit(bad), std::runtime_error);
  EXPECT_NO_THROW(group.submit(good));
  EXPECT_EQ(group.batches(), 2u);
}

// Many threads storing results at once: every one stored once, each job done.
TEST(GroupCommit, ConcurrentResultsAreEachStoredOnce) {
  testing::TempDatabase tmp;
  Store store(tmp.db());
  const Id a = store.create_sweep("a", 0, "{}", jobs(32, 1.0), 3, 1000, 1.0, false, {}, "", "[]", nullptr).id;
  std::vector<Claim> held;
  for (int k = 0; k < 32; ++k) held.push_back(*claim(store, "w" + std::to_string(k)));
  std::vector<std::thread> threads;
  std::atomic<int> stored{0};
  for (const Claim& c : held)
    threads.emplace_back([&, c] {
      bool duplicate = true, found = false;
      const auto changed = store.store_result(c.job_id, result_row(), 1001, &duplicate, &found);
      if (found && !duplicate && changed.size() == 1 && changed[0].job_id == c.job_id) ++stored;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(stored.load(), 32);
  EXPECT_EQ(store.sweep(a, 1002)->jobs.counts.of(JobState::done), 32);
  EXPECT_COUNTS_AGREE(tmp.db(), "concurrent results");
}

}  // namespace
}  // namespace dilatancy::service
