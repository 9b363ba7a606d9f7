#pragma once
// An in-memory CAN bus: every frame one endpoint sends reaches every other endpoint, in
// order, as on a real bus (the sender does not hear itself). Thread-safe, bounded queues.
// For unit tests and benchmarks; `mem:NAME` specs find their bus in a MemoryBusRegistry.

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include <wheg/hardware/can_bus.hpp>

namespace wheg::hardware {

class MemoryBus {
 public:
  explicit MemoryBus(std::string name, std::size_t queue_capacity = 4096);
  ~MemoryBus();
  MemoryBus(const MemoryBus&) = delete;
  MemoryBus& operator=(const MemoryBus&) = delete;

  const std::string& name() const;

  // A new node on the bus. The endpoint may outlive the MemoryBus object.
  std::unique_ptr<CanBus> connect();

  // Two endpoints of a fresh bus: the usual host <-> device pair of a test.
  static std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> pair(
      std::string name = "pair", std::size_t queue_capacity = 4096);

  // Fault injection: every endpoint's send and receive fail with this error from now on
  // (a bus-off controller, a cut cable).
  void fail(Error error);

  struct Shared;  // state shared by the endpoints

 private:
  std::shared_ptr<Shared> shared_;
};

// Named memory buses for `mem:NAME`; owned by whoever wires the program (no global list).
class MemoryBusRegistry {
 public:
  MemoryBus& get(const std::string& name);  // created on first use

 private:
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<MemoryBus>> buses_;
};

}  // namespace wheg::hardware
