#include <wheg/net/client_slots.hpp>

namespace wheg::net {

std::optional<SlotKind> ClientSlots::admit(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  if (clients_.contains(id)) return clients_.at(id);
  if (watchers_ < limits_.watchers) {
    ++watchers_;
    return clients_[id] = SlotKind::watcher;
  }
  if (reserve_ < limits_.reserve) {
    ++reserve_;
    return clients_[id] = SlotKind::reserve;
  }
  return std::nullopt;
}

void ClientSlots::release(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  --(it->second == SlotKind::watcher ? watchers_ : reserve_);
  clients_.erase(it);
}

std::optional<std::uint64_t> ClientSlots::promote(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  const auto it = clients_.find(id);
  if (it == clients_.end() || it->second != SlotKind::reserve) return std::nullopt;
  it->second = SlotKind::watcher;
  --reserve_;
  if (watchers_ < limits_.watchers) {
    ++watchers_;
    return std::nullopt;
  }
  // The map is ordered by id: the first watcher is the oldest. It is never `id` (a reserve
  // client until now), so never the control holder.
  for (auto other = clients_.begin(); other != clients_.end(); ++other) {
    if (other->first == id || other->second != SlotKind::watcher) continue;
    const std::uint64_t evicted = other->first;
    clients_.erase(other);  // its slot is now id's; its release() is a no-op
    return evicted;
  }
  ++watchers_;  // no other watcher (a pool of size 0): id simply takes a slot
  return std::nullopt;
}

std::optional<SlotKind> ClientSlots::kind(std::uint64_t id) const {
  const std::lock_guard lock(mutex_);
  const auto it = clients_.find(id);
  if (it == clients_.end()) return std::nullopt;
  return it->second;
}

std::size_t ClientSlots::count(SlotKind kind) const {
  const std::lock_guard lock(mutex_);
  return kind == SlotKind::watcher ? watchers_ : reserve_;
}

}  // namespace wheg::net
