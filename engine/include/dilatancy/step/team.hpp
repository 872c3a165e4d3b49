#pragma once
// A fixed team of threads that runs one job of a step on all its members at once (the caller
// is member 0), with a barrier inside the job for its phases. Made once per calling thread
// and size (team_of), so a run pays for its threads once, not per step or per chunk.
#include <atomic>
#include <barrier>
#include <cstddef>
#include <thread>
#include <vector>

namespace dilatancy {

class StepTeam {
 public:
  explicit StepTeam(int size);
  ~StepTeam();
  StepTeam(const StepTeam&) = delete;
  StepTeam& operator=(const StepTeam&) = delete;

  int size() const { return size_; }

  // Runs job(member) on every member, member 0 on the calling thread; returns when all have
  // finished. Everything a member wrote is visible to the caller afterwards.
  template <class Job>
  void run(Job& job) {
    job_ = &job;
    call_ = [](void* j, int member) { (*static_cast<Job*>(j))(member); };
    go(0);
  }

  // Inside a job: waits until every member has reached it (their writes then visible to all).
  void sync() { inner_.arrive_and_wait(); }

 private:
  void go(int member);
  void work(int member);

  int size_;
  void* job_ = nullptr;
  void (*call_)(void*, int) = nullptr;
  std::atomic<bool> stop_{false};
  std::barrier<> start_, inner_, end_;
  std::vector<std::thread> threads_;
};

// Member m's equal share of [0, count) among `members`: [count m / T, count (m + 1) / T).
struct Share {
  std::size_t begin, end;
};
inline Share share_of(int members, int m, std::size_t count) {
  const std::size_t size = static_cast<std::size_t>(members), k = static_cast<std::size_t>(m);
  return {count * k / size, count * (k + 1) / size};
}

// body(m, i0, i1) over [0, n) cut into the team's members' equal shares (share_of), or
// body(0, 0, n) on this thread when there is no team. For the
// passes that stream whole arrays (at N = 10⁶ each moves tens of MB: one core does not
// saturate the memory) and must be the same whatever the team: each member writes only its
// own share.
template <class Body>
void split_range(StepTeam* team, std::size_t n, Body&& body) {
  const int members = team ? team->size() : 1;
  if (members == 1) {
    body(0, std::size_t{0}, n);
    return;
  }
  auto job = [&](int m) {
    const Share part = share_of(members, m, n);
    body(m, part.begin, part.end);
  };
  team->run(job);
}

// The calling thread's team of `size` members (created on first use, kept for the thread's
// life; a call with another size replaces it).
StepTeam& team_of(int size);

}  // namespace dilatancy
