#pragma once
// Admission of slow requests (those the server runs on a worker thread, see
// Dispatcher::needs_worker). The control holder's go to a lane of their own, run by a worker
// of their own, so that watchers flooding slow requests neither delay nor refuse them (issue
// 16, finding 9); each watcher also has a cap of its own, so that one watcher cannot take
// every watcher slot. No sockets: tested directly.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>

#include <wheg/core/expected.hpp>

namespace wheg::net {

enum class SlowLane { holder, watchers };

struct SlowRequestLimits {
  std::size_t per_lane = 64;    // waiting or running in one lane
  std::size_t per_client = 16;  // of one watcher (the holder's lane is its own already)
};

class SlowRequestGate {
 public:
  explicit SlowRequestGate(SlowRequestLimits limits) : limits_(limits) {}

  // Any thread. The lane a slow request of `client` runs in, or an error saying which cap
  // it would pass (the server answers it "busy"). Pair each admitted request with leave().
  Expected<SlowLane> enter(std::uint64_t client, bool holds_control);
  void leave(std::uint64_t client, SlowLane lane);

  std::size_t in_lane(SlowLane lane) const;

 private:
  mutable std::mutex mutex_;
  const SlowRequestLimits limits_;
  std::array<std::size_t, 2> lanes_{};
  std::map<std::uint64_t, std::size_t> watchers_;  // a watcher's requests in the watcher lane
};

}  // namespace wheg::net
