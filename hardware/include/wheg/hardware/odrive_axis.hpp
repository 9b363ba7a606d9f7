#pragma once
// What the host knows of each ODrive axis: the last heartbeat and encoder estimate and when
// they arrived. Plain data, updated from decoded messages; the backend's safety checks read it.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <wheg/core/robot_state.hpp>
#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/clock.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg::hardware {

struct AxisStatus {
  std::uint8_t node_id = 0;
  std::string label;  // "axis 0x0C (wheel 1 outer)"

  bool has_heartbeat = false;
  Nanoseconds heartbeat_at{0};
  cansimple::Heartbeat heartbeat{};
  std::uint64_t heartbeats = 0;

  bool has_estimate = false;
  Nanoseconds estimate_at{0};
  cansimple::EncoderEstimates estimate{};
  std::uint64_t estimates = 0;

  bool has_iq = false;
  cansimple::Iq iq{};
  bool has_bus = false;
  cansimple::BusVoltageCurrent bus{};
};

// The eight axes in hub order (hub 2i: wheel i outer, 2i+1: wheel i inner) with a node id
// lookup. Frames of other nodes are counted and ignored.
class AxisSet {
 public:
  AxisSet() { hub_by_node_.fill(-1); }  // no node is ours until from_robot()
  // Node ids from the description; fails on an id above 0x3F or an id used twice.
  static Expected<AxisSet> from_robot(const RobotDescription& robot);

  std::array<AxisStatus, kHubCount>& axes() { return axes_; }
  const std::array<AxisStatus, kHubCount>& axes() const { return axes_; }
  // Hub index of a node id, if it is one of ours.
  std::optional<std::size_t> hub_of(std::uint8_t node_id) const;

  // Updates the axis a message comes from; false when the node is not ours.
  bool apply(const cansimple::Message& message, Nanoseconds now);

  void reset_observations();
  std::uint64_t foreign_frames = 0;

 private:
  std::array<AxisStatus, kHubCount> axes_{};
  std::array<std::int8_t, cansimple::kNodeIdMax + 1> hub_by_node_{};
};

// "axis 0x0C (wheel 1 outer)".
std::string axis_label(std::uint8_t node_id, std::size_t hub);

}  // namespace wheg::hardware
