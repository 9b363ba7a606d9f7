#include <string>

#include <wheg/net/slow_requests.hpp>

namespace wheg::net {
namespace {

std::size_t index(SlowLane lane) {
  return lane == SlowLane::holder ? 0 : 1;
}

}  // namespace

Expected<SlowLane> SlowRequestGate::enter(std::uint64_t client, bool holds_control) {
  const SlowLane lane = holds_control ? SlowLane::holder : SlowLane::watchers;
  const std::lock_guard lock(mutex_);
  std::size_t& in_lane = lanes_[index(lane)];
  if (in_lane >= limits_.per_lane) {
    return Error{std::to_string(limits_.per_lane) + " slow requests waiting" +
                     (holds_control ? "" : " from clients without control") + "; try again",
                 ""};
  }
  if (!holds_control) {
    std::size_t& mine = watchers_[client];
    if (mine >= limits_.per_client) {
      return Error{
          std::to_string(limits_.per_client) + " slow requests of this client waiting; try again",
          ""};
    }
    ++mine;
  }
  ++in_lane;
  return lane;
}

void SlowRequestGate::leave(std::uint64_t client, SlowLane lane) {
  const std::lock_guard lock(mutex_);
  if (lanes_[index(lane)] > 0) --lanes_[index(lane)];
  if (lane == SlowLane::holder) return;
  const auto it = watchers_.find(client);
  if (it == watchers_.end()) return;
  if (--it->second == 0) watchers_.erase(it);
}

std::size_t SlowRequestGate::in_lane(SlowLane lane) const {
  const std::lock_guard lock(mutex_);
  return lanes_[index(lane)];
}

}  // namespace wheg::net
