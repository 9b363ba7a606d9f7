#pragma once
// Websocket client slots: max_clients for anyone with the token (watchers), and a small
// reserve beyond them kept for the client that takes control, so that clients filling every
// watcher slot cannot lock the operator out (issue 16, finding 7). A client admitted into
// the reserve must take control within a grace period (the server closes it otherwise);
// once it holds control it moves into the watcher pool, in place of the oldest watcher when
// the pool is full, so that the reserve is free again for the next reconnect.
// No sockets: tested directly.

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>

namespace wheg::net {

enum class SlotKind { watcher, reserve };

struct ClientSlotLimits {
  std::size_t watchers = 64;
  std::size_t reserve = 2;
};

class ClientSlots {
 public:
  explicit ClientSlots(ClientSlotLimits limits) : limits_(limits) {}

  // Any thread. A slot for a new client `id` (ids grow: a smaller id is an older client),
  // a watcher's while there is one, else one of the reserve's; none when both are full.
  std::optional<SlotKind> admit(std::uint64_t id);
  // The client left (or never got going); unknown ids are ignored (an evicted client).
  void release(std::uint64_t id);

  // Reserve client `id` now holds control: it moves into the watcher pool. Returns the
  // watcher that gives up its slot for it (the oldest; the server closes it), if the pool
  // was full. Nothing happens for a client that is not in the reserve.
  std::optional<std::uint64_t> promote(std::uint64_t id);

  std::optional<SlotKind> kind(std::uint64_t id) const;
  std::size_t count(SlotKind kind) const;

 private:
  mutable std::mutex mutex_;
  const ClientSlotLimits limits_;
  std::map<std::uint64_t, SlotKind> clients_;
  std::size_t watchers_ = 0;
  std::size_t reserve_ = 0;
};

}  // namespace wheg::net
