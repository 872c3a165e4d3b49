// A sweep's state, progress and ETA (server/sweep_status.hpp) and the job states they are told
// in (server/job_state.hpp), on hand-made figures: no database, no server.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "job_state.hpp"
#include "records_json.hpp"
#include "sweep_status.hpp"

namespace dilatancy::service {
namespace {

JobCounts counts(std::int64_t queued, std::int64_t running, std::int64_t done, std::int64_t failed,
                 std::int64_t cancelled) {
  JobCounts c;
  c.of(JobState::queued) = queued;
  c.of(JobState::running) = running;
  c.of(JobState::done) = done;
  c.of(JobState::failed) = failed;
  c.of(JobState::cancelled) = cancelled;
  return c;
}

SweepTally tally(const JobCounts& c, double running_fraction = 0, double running_s_per_job = 0) {
  SweepTally t;
  t.counts = c;
  t.running_fraction = running_fraction;
  t.running_s_per_job = running_s_per_job;
  return t;
}

// Facts for a sweep whose `left` jobs all carry estimates summing to left_s.
EtaFacts estimated(std::int64_t workers, std::int64_t left, double left_s, double longest_s) {
  EtaFacts f;
  f.workers = workers;
  f.left = f.left_estimated = left;
  f.left_estimated_s = left_s;
  f.longest_left_s = longest_s;
  return f;
}

TEST(JobState, NamesAreTheDatabaseAndApiStrings) {
  const char* names[] = {"queued", "running", "done", "failed", "cancelled"};
  ASSERT_EQ(kJobStates.size(), 5u);
  for (std::size_t k = 0; k < kJobStates.size(); ++k) {
    EXPECT_EQ(to_string(kJobStates[k]), names[k]);
    EXPECT_EQ(parse_job_state(names[k]), kJobStates[k]);
  }
  EXPECT_EQ(parse_job_state("Queued"), std::nullopt);
  EXPECT_EQ(parse_job_state(""), std::nullopt);
  EXPECT_EQ(parse_job_state("done "), std::nullopt);
}

TEST(JobState, FinalStatesAreDoneFailedCancelled) {
  EXPECT_FALSE(is_final(JobState::queued));
  EXPECT_FALSE(is_final(JobState::running));
  EXPECT_TRUE(is_final(JobState::done));
  EXPECT_TRUE(is_final(JobState::failed));
  EXPECT_TRUE(is_final(JobState::cancelled));
}

TEST(SweepState, FollowsItsJobs) {
  EXPECT_EQ(sweep_state(counts(0, 0, 0, 0, 0)), JobState::done);  // no jobs: nothing to do
  EXPECT_EQ(sweep_state(counts(4, 0, 0, 0, 0)), JobState::queued);
  EXPECT_EQ(sweep_state(counts(3, 1, 0, 0, 0)), JobState::running);
  EXPECT_EQ(sweep_state(counts(3, 0, 1, 0, 0)), JobState::running);  // some queued, some finished
  EXPECT_EQ(sweep_state(counts(3, 0, 0, 1, 0)), JobState::running);
  EXPECT_EQ(sweep_state(counts(3, 0, 0, 0, 1)), JobState::running);
  EXPECT_EQ(sweep_state(counts(0, 0, 4, 0, 0)), JobState::done);
  EXPECT_EQ(sweep_state(counts(0, 0, 3, 1, 0)), JobState::failed);
  EXPECT_EQ(sweep_state(counts(0, 0, 3, 0, 1)), JobState::cancelled);
  EXPECT_EQ(sweep_state(counts(0, 0, 2, 1, 1)), JobState::failed);  // failed outranks cancelled
  EXPECT_EQ(sweep_state(counts(0, 1, 0, 1, 1)), JobState::running);
}

TEST(SweepProgress, CountsFinishedJobsAndTheRunningFraction) {
  EXPECT_DOUBLE_EQ(sweep_progress(tally(counts(0, 0, 0, 0, 0))), 1.0);
  EXPECT_DOUBLE_EQ(sweep_progress(tally(counts(4, 0, 0, 0, 0))), 0.0);
  // 1 done, 1 failed, 1 cancelled, 2 running at 0.25 and 0.5, 3 queued: (3 + 0.75) / 8.
  EXPECT_DOUBLE_EQ(sweep_progress(tally(counts(3, 2, 1, 1, 1), 0.75)), 3.75 / 8);
  EXPECT_DOUBLE_EQ(jobs_left(tally(counts(3, 2, 1, 1, 1), 0.75)), 4.25);
}

TEST(SweepEta, NothingLeftIsZeroWithoutAskingForFacts) {
  bool asked = false;
  const Eta eta = sweep_eta(tally(counts(0, 0, 5, 1, 0)), false, [&] {
    asked = true;
    return EtaFacts{};
  });
  EXPECT_FALSE(asked);
  ASSERT_TRUE(eta.seconds);
  EXPECT_EQ(*eta.seconds, 0.0);
  EXPECT_FALSE(eta.basis);
  // Running jobs all but done (fractions clamped to 1) leave nothing either.
  EXPECT_EQ(sweep_eta(tally(counts(0, 2, 0, 0, 0), 2.0), false, [] { return EtaFacts{}; }).seconds, 0.0);
}

TEST(SweepEta, EstimatesOverTheWorkersNeverBelowTheLongestJob) {
  const SweepTally t = tally(counts(10, 0, 0, 0, 0));
  // 100 s of work on 4 workers: 25 s, above the longest job (20 s).
  Eta eta = sweep_eta(t, false, [] { return estimated(4, 10, 100, 20); });
  EXPECT_DOUBLE_EQ(*eta.seconds, 25);
  EXPECT_EQ(eta.basis, "cost model");
  // 20 workers for 10 jobs: 10 at a time, so 10 s, but the longest takes 40 s.
  eta = sweep_eta(t, true, [] { return estimated(20, 10, 100, 40); });
  EXPECT_DOUBLE_EQ(*eta.seconds, 40);
  EXPECT_EQ(eta.basis, "preset cost");
  // No worker seen: counted as one.
  eta = sweep_eta(t, false, [] { return estimated(0, 10, 100, 20); });
  EXPECT_DOUBLE_EQ(*eta.seconds, 100);
}

TEST(SweepEta, OwnJobsScaleTheEstimatesFromThreeResults) {
  const SweepTally t = tally(counts(4, 0, 3, 0, 0));
  EtaFacts f = estimated(1, 4, 40, 10);
  f.own = f.own_estimated = 3;
  f.own_wall_s = 60;  // took twice the 30 s estimated
  f.own_estimated_s = 30;
  f.own_mean_wall_s = 20;
  f.recent_estimated = 50;
  f.recent_wall_ratio = 5;  // ignored: the sweep's own jobs say more
  Eta eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 80);
  EXPECT_EQ(eta.basis, "own jobs");

  // Two of its own are too few: the server's recent results scale it instead.
  f.own = f.own_estimated = 2;
  eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 200);
  EXPECT_EQ(eta.basis, "recent results");

  // Own results whose jobs lack estimates cannot scale; nor can fewer than 3 recent ones.
  f.own = 3;
  f.own_estimated = 2;
  f.recent_estimated = 2;
  eta = sweep_eta(t, true, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 40);
  EXPECT_EQ(eta.basis, "preset cost");
}

TEST(SweepEta, JobsWithoutEstimatesUseMeanTimes) {
  // Running at 0.5 and 3 queued: 3.5 jobs left over 2 workers.
  const SweepTally t = tally(counts(3, 1, 0, 0, 0), 0.5, 8);
  EtaFacts f;
  f.workers = 2;
  f.left = 4;
  f.left_estimated = 3;  // one job predates the estimates
  f.left_estimated_s = 30;
  f.own_mean_wall_s = 10;
  f.recent_mean_wall_s = 6;
  Eta eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 3.5 * 10 / 2);
  EXPECT_EQ(eta.basis, "own jobs");
  f.own_mean_wall_s = 0;
  eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 3.5 * 6 / 2);
  EXPECT_EQ(eta.basis, "recent results");
  f.recent_mean_wall_s = 0;
  eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 3.5 * 8 / 2);
  EXPECT_EQ(eta.basis, "running jobs");
  // Nothing says how long a job takes: unknown.
  eta = sweep_eta(tally(counts(3, 1, 0, 0, 0), 0.5, 0), false, [&] { return f; });
  EXPECT_FALSE(eta.seconds);
  EXPECT_FALSE(eta.basis);
  // Estimates that sum to nothing fall back the same way.
  f = estimated(1, 4, 0, 0);
  f.own_mean_wall_s = 10;
  eta = sweep_eta(t, false, [&] { return f; });
  EXPECT_DOUBLE_EQ(*eta.seconds, 35);
  EXPECT_EQ(eta.basis, "own jobs");
}

TEST(SweepEta, ParallelWorkIsTheWholeJobsLeft) {
  // 1.5 jobs left and 8 workers: two jobs run at once, not eight.
  const SweepTally t = tally(counts(1, 1, 0, 0, 0), 0.5);
  EtaFacts f;
  f.workers = 8;
  f.recent_mean_wall_s = 10;
  EXPECT_DOUBLE_EQ(*sweep_eta(t, false, [&] { return f; }).seconds, 1.5 * 10 / 2);
}

TEST(SweepSummary, JsonCarriesTheApiFields) {
  SweepRecord r;
  r.id = 7;
  r.name = "s";
  r.description = "d";
  r.tags_json = R"(["a"])";
  r.priority = 3;
  r.spec_json = R"({"name": "s"})";
  r.created_at = 12.5;
  r.estimated_job_s = 2.0;
  r.jobs = tally(counts(1, 1, 2, 0, 0), 0.5);
  r.jobs.reused = 1;
  const SweepSummary s = summarise(r, [] {
    EtaFacts f;
    f.recent_mean_wall_s = 4;
    return f;
  });
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["id"], 7);
  EXPECT_EQ(j["state"], "running");
  EXPECT_EQ(j["counts"], (nlohmann::json{{"queued", 1}, {"running", 1}, {"done", 2}, {"failed", 0}, {"cancelled", 0}}));
  EXPECT_EQ(j["total"], 4);
  EXPECT_EQ(j["reused"], 1);
  EXPECT_DOUBLE_EQ(j["progress"].get<double>(), 2.5 / 4);
  EXPECT_DOUBLE_EQ(j["eta_s"].get<double>(), 1.5 * 4);
  EXPECT_EQ(j["eta_basis"], "recent results");
  EXPECT_EQ(j["estimated_job_s"], 2.0);
  EXPECT_EQ(j["tags"], nlohmann::json::array({"a"}));
  EXPECT_EQ(j["spec"]["name"], "s");
  for (const char* key : {"name", "description", "priority", "created_at"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j.size(), 15u) << j.dump();

  const nlohmann::json e = sweep_event_json(s);
  EXPECT_EQ(e, (nlohmann::json{{"id", 7}, {"state", "running"}, {"counts", j["counts"]}, {"progress", j["progress"]},
                               {"eta_s", j["eta_s"]}}));
}

}  // namespace
}  // namespace dilatancy::service
