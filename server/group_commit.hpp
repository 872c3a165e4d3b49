#pragma once
// Group commit (issue 33): writers arriving together share one transaction and one fsync, and
// none returns before the commit that holds its write is durable. No thread of its own: the
// first writer to find no commit under way leads — it takes every write queued so far and
// commits them as one batch — while the others wait; when it is done, the next waiting writer
// leads the writes queued meanwhile. A lone writer commits at once, as before; under load a
// batch grows to what arrived during the previous fsync.
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <vector>

namespace dilatancy::service {

template <class Write>
class GroupCommit {
 public:
  // `commit(batch)` stores them all durably or throws (then each write of the batch throws it);
  // it may also set a per-write error of its own in the write.
  explicit GroupCommit(std::function<void(const std::vector<Write*>&)> commit) : commit_(std::move(commit)) {}

  // Blocks until `w` is durable (or its batch failed: rethrown here).
  void submit(Write& w) {
    Slot me;
    me.write = &w;
    std::unique_lock lock(mutex_);
    queue_.push_back(&me);
    while (!me.done) {
      if (leading_) {
        turn_.wait(lock);
        continue;
      }
      leading_ = true;
      std::vector<Slot*> batch;
      batch.swap(queue_);
      lock.unlock();
      std::exception_ptr error;
      try {
        std::vector<Write*> writes;
        writes.reserve(batch.size());
        for (Slot* s : batch) writes.push_back(s->write);
        commit_(writes);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      for (Slot* s : batch) {
        s->error = error;
        s->done = true;
      }
      ++batches_;
      written_ += batch.size();
      leading_ = false;
      turn_.notify_all();
    }
    if (me.error) std::rethrow_exception(me.error);
  }

  // Writes queued behind the commit under way.
  std::size_t waiting() {
    std::lock_guard lock(mutex_);
    return queue_.size();
  }
  // Batches committed and writes in them, since the start.
  std::size_t batches() {
    std::lock_guard lock(mutex_);
    return batches_;
  }
  std::size_t written() {
    std::lock_guard lock(mutex_);
    return written_;
  }

 private:
  struct Slot {
    Write* write = nullptr;
    bool done = false;
    std::exception_ptr error;
  };

  std::function<void(const std::vector<Write*>&)> commit_;
  std::mutex mutex_;
  std::condition_variable turn_;
  std::vector<Slot*> queue_;
  bool leading_ = false;
  std::size_t batches_ = 0, written_ = 0;
};

}  // namespace dilatancy::service
