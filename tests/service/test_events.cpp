// The event ring behind GET /api/events (server/events.cpp), without a server: where a reader
// that comes back with Last-Event-ID resumes, and when it is told to resync instead.
#include <gtest/gtest.h>

#include <string>

#include "events.hpp"

namespace {

using dilatancy::service::EventHub;

std::string id_in(const std::string& sse) {
  const auto at = sse.find("id: ");
  return sse.substr(at + 4, sse.find('\n', at) - at - 4);
}

TEST(EventHub, ReaderWithoutAnIdStartsAtTheNewestEvent) {
  EventHub hub(16);
  hub.publish("job", {{"id", 1}});
  bool resync = true;
  std::uint64_t cursor = hub.start(std::nullopt, resync);
  EXPECT_FALSE(resync);
  EXPECT_TRUE(hub.wait(cursor, 0).events.empty());  // the old event is not sent
  hub.publish("job", {{"id", 2}});
  const auto batch = hub.wait(cursor, 0);
  ASSERT_EQ(batch.events.size(), 1u);
  EXPECT_NE(batch.events[0]->find("\"id\":2"), std::string::npos);
}

TEST(EventHub, ReconnectWithLastEventIdReplaysWhatWasMissed) {
  EventHub hub(16);
  bool resync = false;
  std::uint64_t cursor = hub.start(std::nullopt, resync);
  for (int k = 1; k <= 5; ++k) hub.publish("job", {{"k", k}});
  const auto seen = hub.wait(cursor, 0).events;
  ASSERT_EQ(seen.size(), 5u);
  // The reader saw up to k = 2, dropped, and comes back naming it.
  std::uint64_t again = hub.start(id_in(*seen[1]), resync);
  EXPECT_FALSE(resync);
  const auto replay = hub.wait(again, 0).events;
  ASSERT_EQ(replay.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(*replay[i], *seen[i + 2]);
}

TEST(EventHub, AnIdOlderThanTheRingOrFromAnotherRunAsksForAResync) {
  EventHub hub(16);
  bool resync = false;
  std::uint64_t cursor = hub.start(std::nullopt, resync);
  hub.publish("job", {{"k", 0}});
  const std::string oldest = id_in(*hub.wait(cursor, 0).events.at(0));
  for (int k = 1; k <= 40; ++k) hub.publish("job", {{"k", k}});  // the ring holds 16
  hub.start(oldest, resync);
  EXPECT_TRUE(resync) << "the events after " << oldest << " are gone";

  hub.start("0123abc-3", resync);  // another server run
  EXPECT_TRUE(resync);
  hub.start(hub.run() + "-999999", resync);  // ahead of anything published
  EXPECT_TRUE(resync);
  hub.start(hub.run() + "-x", resync);
  EXPECT_TRUE(resync);
  // The newest id resumes with nothing to replay.
  const std::uint64_t at = hub.start(hub.run() + "-41", resync);
  EXPECT_FALSE(resync);
  EXPECT_EQ(at, 41u);
}

TEST(EventHub, AReaderThatFallsBehindTheRingIsToldToResync) {
  EventHub hub(16);
  bool resync = false;
  std::uint64_t cursor = hub.start(std::nullopt, resync);
  for (int k = 1; k <= 17; ++k) hub.publish("job", {{"k", k}});
  auto batch = hub.wait(cursor, 0);
  EXPECT_TRUE(batch.resync);
  EXPECT_TRUE(batch.events.empty());
  EXPECT_EQ(cursor, 17u);  // it goes on from the newest
  const std::string e = hub.resync_event("behind", cursor);
  EXPECT_EQ(id_in(e), hub.run() + "-17");
  EXPECT_NE(e.find("event: resync"), std::string::npos);
  hub.publish("job", {{"k", 18}});
  batch = hub.wait(cursor, 0);
  EXPECT_FALSE(batch.resync);
  ASSERT_EQ(batch.events.size(), 1u);
}

TEST(EventHub, CloseWakesAWaitingReader) {
  EventHub hub(16);
  bool resync = false;
  std::uint64_t cursor = hub.start(std::nullopt, resync);
  hub.close();
  EXPECT_TRUE(hub.wait(cursor, 60000).events.empty());  // returns at once, not after a minute
  EXPECT_TRUE(hub.closed());
}

}  // namespace
