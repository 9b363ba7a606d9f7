#pragma once
// Requests handed to a session's loop thread. call() queues a task from any other thread
// and waits for its Status; the loop thread runs what take() returns between two ticks, so
// the task may touch loop-thread state without a lock. After close(), call() is refused.

#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>

#include "wheg/core/expected.hpp"

namespace wheg {

class LoopTasks {
 public:
  // `wake` is called after each task is queued: the loop's way to stop waiting for its next
  // tick (it should lock the mutex the loop waits with, so the wake-up is not lost).
  explicit LoopTasks(std::function<void()> wake = {});

  // Any thread but the loop's: runs `task` on the loop thread and returns its Status.
  Status call(std::function<Status()> task);

  // Loop thread: the tasks queued so far, in order.
  std::deque<std::function<void()>> take();
  // Whether a task waits (for the loop's wait predicate).
  bool pending() const;

  // Refuses further calls ("the session is stopping"). Tasks queued before still run if
  // the loop takes them; a loop that exits instead must call drop() so no caller hangs.
  void close();
  // Fails the tasks still queued with "the session stopped".
  void drop();

 private:
  struct Queued {
    std::function<Status()> task;
    std::shared_ptr<std::promise<Status>> done;
  };

  std::function<void()> wake_;
  mutable std::mutex mutex_;
  std::deque<Queued> queued_;
  bool closed_ = false;
};

}  // namespace wheg
