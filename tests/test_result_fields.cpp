// The measured fields as one table (issue 31; server/result_fields.hpp): a field is stored in
// a column of its name, read back by name into the record, and a database whose results table
// lacks a field's column — one made before the field existed — gets the column at open,
// filled from each stored result's JSON where the engine reported the field, null elsewhere.
#include <gtest/gtest.h>

#include <string>

#include "events.hpp"
#include "service.hpp"
#include "sqlite.hpp"
#include "store.hpp"
#include "store_queue.hpp"
#include "temp_database.hpp"

namespace dilatancy::service {
namespace {


// Stores every queued job with a result whose JSON reports `msd` for the stroboscopic
// displacement where msd >= 0 and lacks the key where msd < 0 (an older engine's).
void store_all(Store& store, double msd) {
  testing::answer_queue(store, [msd](ResultRecord& row) {
    nlohmann::json result = {{"delta_phi", 1e-3 * row.seed}};
    row[DILATANCY_RESULT_FIELD("delta_phi")] = 1e-3 * row.seed;
    if (msd >= 0) {
      result["stroboscopic_msd"] = msd * row.seed;
      row[DILATANCY_RESULT_FIELD("stroboscopic_msd")] = msd * row.seed;
    }
    row.result_json = result.dump();
  });
}

// Two seeds at one point; sweeps at other γ have other jobs (not reused results).
nlohmann::json sweep(const char* name, double gamma = 0.01) {
  return {{"name", name}, {"preset", "draft"}, {"pressure", {2e-3}}, {"mu", {1}}, {"gamma", {gamma}}, {"seeds", 2}};
}

TEST(ResultFields, EveryFieldIsAColumnReadBackByName) {
  static_assert(DILATANCY_RESULT_FIELD("delta_phi") == 0);
  EXPECT_EQ(result_field_index("no_such_field"), kResultFieldCount);
  testing::TempDatabase tmp;
  Store store(tmp.db());
  EventHub events(16);
  Service service(store, events, ServiceConfig{});
  service.submit_sweep(sweep("now"));
  store_all(store, 0.5);
  ResultFilter all;
  int rows = 0;
  store.for_each_result(all, [&](const ResultRecord& r) {
    ++rows;
    EXPECT_DOUBLE_EQ(*r[DILATANCY_RESULT_FIELD("delta_phi")], 1e-3 * r.seed);
    EXPECT_DOUBLE_EQ(*r[DILATANCY_RESULT_FIELD("stroboscopic_msd")], 0.5 * r.seed);
    EXPECT_FALSE(r[DILATANCY_RESULT_FIELD("irreversible_fraction")].has_value());
  });
  EXPECT_EQ(rows, 2);
}

TEST(ResultFields, AMissingColumnIsAddedAndFilledFromTheStoredResults) {
  testing::TempDatabase tmp;
  {
    Store store(tmp.db());
    EventHub events(16);
    Service service(store, events, ServiceConfig{});
    service.submit_sweep(sweep("reported"));
    store_all(store, 0.25);  // their JSON has the field
    service.submit_sweep(sweep("older engine", 0.02));
  }
  {
    // The database as a server before the field would have left it: no such column.
    sql::Connection db(tmp.db());
    db.exec("ALTER TABLE results DROP COLUMN stroboscopic_msd");
  }
  {
    Store store(tmp.db());
    store_all(store, -1);  // these lack it: null
    ResultFilter all;
    int with = 0, without = 0;
    store.for_each_result(all, [&](const ResultRecord& r) {
      const auto& msd = r[DILATANCY_RESULT_FIELD("stroboscopic_msd")];
      if (msd) {
        ++with;
        EXPECT_DOUBLE_EQ(*msd, 0.25 * r.seed) << "filled from the result's JSON";
      } else {
        ++without;
      }
    });
    EXPECT_EQ(with, 2);
    EXPECT_EQ(without, 2);
  }
  Store again(tmp.db());  // and a store opened on it once more finds the column there
  ResultFilter all;
  int rows = 0;
  again.for_each_result(all, [&](const ResultRecord&) { ++rows; });
  EXPECT_EQ(rows, 4);
}

}  // namespace
}  // namespace dilatancy::service
