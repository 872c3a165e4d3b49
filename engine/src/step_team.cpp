#include "dilatancy/step/team.hpp"

#include <memory>

namespace dilatancy {

StepTeam::StepTeam(int size) : size_(size), start_(size), inner_(size), end_(size) {
  threads_.reserve(static_cast<std::size_t>(size - 1));
  for (int m = 1; m < size; ++m) threads_.emplace_back([this, m] { work(m); });
}

StepTeam::~StepTeam() {
  stop_.store(true, std::memory_order_relaxed);
  start_.arrive_and_wait();  // the barrier orders the store before the members read it
  for (std::thread& t : threads_) t.join();
}

void StepTeam::go(int member) {
  start_.arrive_and_wait();
  call_(job_, member);
  end_.arrive_and_wait();
}

void StepTeam::work(int member) {
  for (;;) {
    start_.arrive_and_wait();
    if (stop_.load(std::memory_order_relaxed)) return;
    call_(job_, member);
    end_.arrive_and_wait();
  }
}

StepTeam& team_of(int size) {
  thread_local std::unique_ptr<StepTeam> team;
  if (!team || team->size() != size) {
    team.reset();
    team = std::make_unique<StepTeam>(size);
  }
  return *team;
}

}  // namespace dilatancy
