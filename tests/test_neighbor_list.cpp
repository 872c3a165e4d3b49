// The Verlet list holds every touching pair, none twice, and carries tangential history.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <dilatancy/neighbor_list.hpp>

#include "scenes.hpp"

namespace dilatancy {
namespace {

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force_touching(const State& s) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  const auto& p = s.particles;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      if (i >= s.n_bulk && j >= s.n_bulk) continue;
      double dx = p.x[i] - p.x[j];
      dx -= s.box.lx * std::nearbyint(dx / s.box.lx);
      double dy = p.y[i] - p.y[j];
      if (s.box.periodic_y) dy -= s.box.ly * std::nearbyint(dy / s.box.ly);
      const double r = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy <= r * r) out.insert({i, j});
    }
  return out;
}

void expect_list_covers_contacts(const State& s) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    ASSERT_LT(s.pairs.first[k], s.pairs.second[k]);
    ASSERT_TRUE(listed.insert({s.pairs.first[k], s.pairs.second[k]}).second) << "pair listed twice";
  }
  for (const auto& c : brute_force_touching(s)) EXPECT_TRUE(listed.count(c)) << c.first << "-" << c.second;
}

TEST(NeighborList, PeriodicBoxListsEveryContactOnce) {
  SceneSetup s = prepare_scene(testing::periodic_packing(300, 0.86, 0.01, 0.5, 3));
  StepSums sums;
  for (int k = 0; k < 20; ++k) {
    advance(s.state, s.effects, s.settings, 250, sums);
    expect_list_covers_contacts(s.state);
  }
  EXPECT_GT(s.state.pairs.builds, 1);
}

TEST(NeighborList, WalledShearedPackingListsEveryContactOnce) {
  ProtocolResult r = run_protocol(testing::one_fast_cycle(200, 1.0, 0.5));
  expect_list_covers_contacts(r.final_state);
}

TEST(NeighborList, RebuildCarriesTangentialHistory) {
  SceneSetup s = prepare_scene(testing::periodic_packing(200, 0.86, 0.01, 0.5, 5));
  StepSums sums;
  advance(s.state, s.effects, s.settings, 500, sums);
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> before;
  for (std::size_t k = 0; k < s.state.pairs.size(); ++k)
    before[{s.state.pairs.first[k], s.state.pairs.second[k]}] = s.state.pairs.history[k];
  build_pairs(s.state);
  std::size_t nonzero = 0;
  for (std::size_t k = 0; k < s.state.pairs.size(); ++k) {
    const auto key = std::make_pair(s.state.pairs.first[k], s.state.pairs.second[k]);
    const auto it = before.find(key);
    const double expected = it == before.end() ? 0.0 : it->second;
    EXPECT_EQ(s.state.pairs.history[k], expected);
    nonzero += expected != 0.0;
  }
  EXPECT_GT(nonzero, 10u) << "a packing with friction must have stored springs";
}

}  // namespace
}  // namespace dilatancy
