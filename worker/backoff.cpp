#include "backoff.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>

namespace dilatancy::worker {

namespace {

// SplitMix64's finaliser: nearby inputs (consecutive pids, close start times) give unrelated
// seeds.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t process_seed() {
  static const std::uint64_t base = [] {
    const auto ns = std::chrono::system_clock::now().time_since_epoch();
    return mix(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(ns).count()) ^
               (static_cast<std::uint64_t>(::getpid()) << 32));
  }();
  static std::atomic<std::uint64_t> counter{0};
  return mix(base ^ mix(counter.fetch_add(1)));
}

Backoff::Backoff(double first_s, double cap_s, std::uint64_t seed)
    : first_(first_s), cap_(std::max(cap_s, first_s)), ceiling_(first_s), rng_(seed) {}

double Backoff::next() {
  const double c = ceiling_;
  std::uniform_real_distribution<double> half(0.0, c / 2);
  const double wait = std::clamp(c / 2 + half(rng_), first_ / 2, cap_);
  ceiling_ = std::min(2 * ceiling_, cap_);
  return wait;
}

}  // namespace dilatancy::worker
