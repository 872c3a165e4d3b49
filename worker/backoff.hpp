#pragma once
// The worker's waits between retries (claims, result delivery) while the server is down or
// answers 5xx: exponential backoff with jitter, so that the fifty pilots of a cluster, all
// cut off by one server restart, do not come back in lockstep (issue 15).
//
// "Equal jitter" (Marc Brooker, "Exponential Backoff And Jitter", AWS Architecture Blog,
// 2015): a ceiling c starts at `first_s` and doubles after every wait up to `cap_s`; each wait
// is c/2 + U(0, c/2), in [c/2, c]. Chosen over "full jitter" (U(0, c)) because a worker's
// retries are few (one worker, one outstanding request), so the blog's argument for full
// jitter (the least total work for many contending clients) weighs little, while full
// jitter's waits near 0 would turn a down server into a tight retry loop now and then, and
// make the logged "retry in X s" meaningless as a bound. Half the ceiling is spread at random,
// which decorrelates the pilots within a couple of rounds; the mean wait is 3/4 of the ceiling.
#include <cstdint>
#include <random>

namespace dilatancy::worker {

// A seed that differs between processes and between starts: pid, wall-clock nanoseconds and
// a per-process counter (two Backoffs of one process draw different sequences), mixed.
std::uint64_t process_seed();

class Backoff {
 public:
  // 0 < first_s; cap_s is raised to first_s when smaller.
  Backoff(double first_s, double cap_s, std::uint64_t seed = process_seed());

  // The wait before the next try, in [ceiling()/2, ceiling()]; then the ceiling doubles, up
  // to the cap. Every wait is within [first_s / 2, cap_s].
  double next();
  // After a success: the ceiling back to first_s.
  void reset() { ceiling_ = first_; }

  double ceiling() const { return ceiling_; }
  double first() const { return first_; }
  double cap() const { return cap_; }

 private:
  double first_, cap_, ceiling_;
  std::mt19937_64 rng_;
};

}  // namespace dilatancy::worker
