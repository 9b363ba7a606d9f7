#pragma once
// What the pump hands every websocket client: one snapshot's telemetry frames, each encoded
// once, by the first client that sends it, and the new events' frames.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <wheg/net/protocol.hpp>

namespace wheg::net::detail {

using Text = std::shared_ptr<const std::string>;

constexpr std::size_t kTelemetrySlots = 3;  // state, controller, contacts

class TickFrames {
 public:
  explicit TickFrames(std::shared_ptr<const Snapshot> snapshot) : snapshot_(std::move(snapshot)) {}

  std::uint64_t seq() const { return snapshot_->seq; }
  const Snapshot* snapshot() const { return snapshot_.get(); }

  // Any thread; `slot` is a Stream below kTelemetrySlots.
  const Text& frame(std::size_t slot);

 private:
  std::shared_ptr<const Snapshot> snapshot_;
  std::array<std::once_flag, kTelemetrySlots> once_;
  std::array<Text, kTelemetrySlots> frames_;
};

// The current tick (maybe unchanged) and new events.
struct Pulse {
  std::shared_ptr<TickFrames> tick;
  std::shared_ptr<const std::vector<Text>> events;
};

}  // namespace wheg::net::detail
