#include "wheg/core/loop_tasks.hpp"

#include <utility>

namespace wheg {

LoopTasks::LoopTasks(std::function<void()> wake) : wake_(std::move(wake)) {}

Status LoopTasks::call(std::function<Status()> task) {
  auto done = std::make_shared<std::promise<Status>>();
  auto result = done->get_future();
  {
    std::lock_guard lock(mutex_);
    if (closed_) return Error{"the session is stopping", ""};
    queued_.push_back({std::move(task), done});
  }
  if (wake_) wake_();
  return result.get();
}

std::deque<std::function<void()>> LoopTasks::take() {
  std::deque<Queued> queued;
  {
    std::lock_guard lock(mutex_);
    queued.swap(queued_);
  }
  std::deque<std::function<void()>> runnable;
  for (auto& q : queued) {
    runnable.push_back([q = std::move(q)] { q.done->set_value(q.task()); });
  }
  return runnable;
}

bool LoopTasks::pending() const {
  std::lock_guard lock(mutex_);
  return !queued_.empty();
}

void LoopTasks::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
}

void LoopTasks::drop() {
  std::deque<Queued> queued;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    queued.swap(queued_);
  }
  for (auto& q : queued) q.done->set_value(Error{"the session stopped", ""});
}

}  // namespace wheg
