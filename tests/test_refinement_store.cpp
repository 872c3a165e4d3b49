// A round of an adaptive sweep lands once (issue 18): results stored with no planning after
// them — a server killed between its last result and the next round — then the store reopened
// on the same SQLite file and the service resumed, again and from several threads at once.
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "events.hpp"
#include "service.hpp"
#include "store.hpp"
#include "store_queue.hpp"
#include "temp_database.hpp"

namespace dilatancy::service {
namespace {


nlohmann::json adaptive_body() {
  return {{"name", "adaptive"},
          {"preset", "draft"},
          {"pressure", {2e-3}},
          {"mu", {1}},
          {"gamma", {1e-3, 1e-2, 0.1, 1}},
          {"seeds", 3},
          {"goal", {{"gamma_resolution", 1.2}}}};
}

// Compaction up to γ = 0.01, dilatancy from 0.1: the onset lies in (0.01, 0.1).
double synthetic_delta_phi(double gamma, long long seed) {
  return (gamma <= 0.011 ? 1e-3 : -1e-2) + 1e-5 * static_cast<double>(seed);
}

// Claims and stores every queued job through the store alone: no service, so no planning.
int run_queue_without_planning(Store& store) {
  return testing::answer_queue(store, [](ResultRecord& row) {
    row[DILATANCY_RESULT_FIELD("delta_phi")] = synthetic_delta_phi(row.gamma, row.seed);
  });
}

TEST(RefinementStore, ARoundLeftUnplannedIsPlannedOnceAfterARestart) {
  testing::TempDatabase tmp;
  long long id = 0;
  {
    Store store(tmp.db());
    EventHub events(16);
    Service service(store, events, ServiceConfig{});
    id = service.submit_sweep(adaptive_body()).at("id").get<long long>();
    EXPECT_EQ(run_queue_without_planning(store), 12);
    ASSERT_TRUE(store.last_round(id));
    EXPECT_EQ(store.last_round(id)->round, 0);  // the "crash": the batch ended, nothing planned
  }
  Store store(tmp.db());  // the restart
  EventHub events(16);
  Service service(store, events, ServiceConfig{});
  service.resume_refinements();
  const auto first = store.last_round(id);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->round, 1);
  EXPECT_EQ(first->outcome, "batch");
  // γ = 0.03162 (the onset, and beside the peak at 0.01) and 0.003162 (the peak's other side),
  // each at the grid's 3 seeds.
  EXPECT_EQ(first->jobs, 6);
  const auto jobs_after_one = store.refinement_facts(id).jobs.size();
  EXPECT_EQ(jobs_after_one, 18u);

  // Planned again, and concurrently: the batch is not done, nothing more lands.
  service.resume_refinements();
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) threads.emplace_back([&] { service.refine(id); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(store.last_round(id)->round, 1);
  EXPECT_EQ(store.refinement_facts(id).jobs.size(), jobs_after_one);

  // The same round written twice by the store itself: refused, nothing written.
  RefinementRoundRecord again;
  again.round = 1;
  again.reason = "again";
  EXPECT_EQ(store.add_round(id, again, {}, 3, 1e9), -1);
  EXPECT_EQ(store.refinement_rounds(id).size(), 2u);

  // Run on to the end, a restart between every round: each round once, in order.
  for (int round = 2; round < 20; ++round) {
    if (run_queue_without_planning(store) == 0) break;
    Store reopened(tmp.db());
    EventHub hub(16);
    Service next(reopened, hub, ServiceConfig{});
    next.resume_refinements();
    next.resume_refinements();
  }
  const auto rounds = store.refinement_rounds(id);
  ASSERT_GE(rounds.size(), 3u);
  for (std::size_t k = 0; k < rounds.size(); ++k) EXPECT_EQ(rounds[k].round, static_cast<int>(k));
  EXPECT_EQ(rounds.back().outcome, "goal") << rounds.back().reason;
  int planned = 0;
  for (const auto& r : rounds) planned += r.jobs;
  EXPECT_EQ(planned, static_cast<int>(store.refinement_facts(id).jobs.size()));
}

}  // namespace
}  // namespace dilatancy::service
