#include <algorithm>
#include <utility>

#include <wheg/core/session.hpp>

namespace wheg {

DriveMailbox::DriveMailbox(DriveCommand initial) {
  pending_.command = initial;
  pending_.received = std::chrono::steady_clock::now();
}

void DriveMailbox::post(const DriveRequest& request) {
  const std::lock_guard lock(mutex_);
  pending_ = request;
  stopped_ = false;
}

void DriveMailbox::stop_now() {
  const std::lock_guard lock(mutex_);
  pending_.command.v_m_s = 0.0;
  pending_.command.w_rad_s = 0.0;
  stopped_ = false;
}

DriveMailbox::Take DriveMailbox::take(SteadyTime now) {
  const std::lock_guard lock(mutex_);
  Take out;
  out.command = pending_.command;
  const bool moving = pending_.command.v_m_s != 0.0 || pending_.command.w_rad_s != 0.0;
  const std::chrono::duration<double> age = now - pending_.received;
  if (moving && age.count() > pending_.deadman_s) {
    out.command.v_m_s = 0.0;
    out.command.w_rad_s = 0.0;
    out.deadman_stopped = true;
    out.deadman_tripped = !stopped_;
    stopped_ = true;
  }
  return out;
}

void SnapshotSlot::publish(std::shared_ptr<const Snapshot> snapshot) {
  std::shared_ptr<const Snapshot> old;
  {
    const std::lock_guard lock(mutex_);
    old = std::exchange(snapshot_, std::move(snapshot));
  }
  // `old` may be the last reference: free it outside the lock.
}

std::shared_ptr<const Snapshot> SnapshotSlot::load() const {
  const std::lock_guard lock(mutex_);
  return snapshot_;
}

EventLog::EventLog(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 1)) {}

std::uint64_t EventLog::push(double t_s, EventKind kind, std::string code, std::string source,
                             std::string message) {
  const std::lock_guard lock(mutex_);
  SessionEvent event{next_seq_++,       t_s, kind, std::move(code), std::move(source),
                     std::move(message)};
  events_.push_back(std::move(event));
  while (events_.size() > capacity_) events_.pop_front();
  return events_.back().seq;
}

EventBatch EventLog::after(std::uint64_t after_seq, std::size_t max_count) const {
  const std::lock_guard lock(mutex_);
  EventBatch batch;
  if (events_.empty() || after_seq >= next_seq_ - 1) return batch;
  const std::uint64_t first = events_.front().seq;
  if (after_seq + 1 < first) batch.missed = first - after_seq - 1;
  const std::uint64_t start = std::max(after_seq + 1, first);
  for (std::uint64_t seq = start; seq < next_seq_ && batch.events.size() < max_count; ++seq) {
    batch.events.push_back(events_[static_cast<std::size_t>(seq - first)]);
  }
  return batch;
}

std::uint64_t EventLog::last_seq() const {
  const std::lock_guard lock(mutex_);
  return next_seq_ - 1;
}

}  // namespace wheg
