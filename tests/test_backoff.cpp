// The worker's retry backoff (worker/backoff.hpp): equal jitter, so that pilots cut off by one
// server restart do not retry in lockstep (issue 15).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "backoff.hpp"

namespace dilatancy::worker {
namespace {

std::vector<double> waits(std::uint64_t seed, int count, double first = 0.5, double cap = 30) {
  Backoff b(first, cap, seed);
  std::vector<double> out;
  for (int k = 0; k < count; ++k) out.push_back(b.next());
  return out;
}

// Every wait lies in [first/2, cap], and in [c/2, c] for its ceiling c = min(first 2^k, cap).
TEST(Backoff, WaitsStayWithinTheirBounds) {
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (const auto& [first, cap] : std::vector<std::pair<double, double>>{{0.5, 30}, {0.5, 0.5}, {0.1, 0.1}, {0.5, 3}}) {
      const auto w = waits(seed, 20, first, cap);
      for (std::size_t k = 0; k < w.size(); ++k) {
        const double c = std::min(first * std::pow(2.0, static_cast<double>(k)), cap);
        ASSERT_GE(w[k], first / 2) << "seed " << seed << " try " << k;
        ASSERT_LE(w[k], cap) << "seed " << seed << " try " << k;
        ASSERT_GE(w[k], c / 2) << "seed " << seed << " try " << k;
        ASSERT_LE(w[k], c) << "seed " << seed << " try " << k;
      }
    }
  }
}

// The mean wait of try k over many seeds is 3/4 of its ceiling: it doubles from try to try
// until the cap, then stays at 3/4 of the cap.
TEST(Backoff, GrowsGeometricallyInExpectation) {
  constexpr int kSeeds = 10000, kTries = 9;  // ceilings 0.5 .. 64 s, capped at 30 s from try 6
  std::vector<double> mean(kTries, 0.0);
  for (int s = 0; s < kSeeds; ++s) {
    const auto w = waits(static_cast<std::uint64_t>(s) * 7919 + 1, kTries);
    for (int k = 0; k < kTries; ++k) mean[k] += w[k] / kSeeds;
  }
  for (int k = 0; k < kTries; ++k) {
    const double c = std::min(0.5 * std::pow(2.0, k), 30.0);
    // U(c/2, c) has standard deviation c/sqrt(48): the mean of 10000 has a standard error of
    // 0.19 % of 3c/4, so 1 % is over 5 standard errors (and the seeds are fixed).
    EXPECT_NEAR(mean[k], 0.75 * c, 0.01 * 0.75 * c) << "try " << k;
  }
  for (int k = 0; k + 1 < 6; ++k) EXPECT_NEAR(mean[k + 1] / mean[k], 2.0, 0.04) << "try " << k;
  EXPECT_NEAR(mean[8] / mean[7], 1.0, 0.03) << "at the cap";
}

// Two seeds give different waits (the whole point); one seed gives the same sequence again.
TEST(Backoff, DifferentSeedsDiffer) {
  const auto a = waits(1, 10), b = waits(2, 10), a2 = waits(1, 10);
  EXPECT_EQ(a, a2);
  int differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differing += a[k] != b[k];
  EXPECT_EQ(differing, 10);

  // Fifty pilots seeded as the worker seeds them (process_seed), all retrying at once after a
  // restart: their first waits spread over [0.25, 0.5] s instead of all being 0.5 s.
  std::set<double> first_waits;
  double lo = 1, hi = 0;
  for (int p = 0; p < 50; ++p) {
    Backoff b(0.5, 30, process_seed());
    const double w = b.next();
    first_waits.insert(w);
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  EXPECT_EQ(first_waits.size(), 50u);
  EXPECT_GT(hi - lo, 0.1) << "fifty waits uniform over 0.25 s span far more than 0.1 s";
}

TEST(Backoff, ResetStartsOver) {
  Backoff b(0.5, 30, 42);
  for (int k = 0; k < 5; ++k) b.next();
  EXPECT_DOUBLE_EQ(b.ceiling(), 16);
  b.reset();
  EXPECT_DOUBLE_EQ(b.ceiling(), 0.5);
  const double w = b.next();
  EXPECT_GE(w, 0.25);
  EXPECT_LE(w, 0.5);
  EXPECT_DOUBLE_EQ(b.ceiling(), 1);
  Backoff small(0.5, 0.1, 1);  // a cap below the first wait is raised to it
  EXPECT_DOUBLE_EQ(small.cap(), 0.5);
}

}  // namespace
}  // namespace dilatancy::worker
