#include <cstdio>

#include <wheg/hardware/odrive_axis.hpp>

namespace wheg::hardware {

std::string axis_label(std::uint8_t node_id, std::size_t hub) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "axis 0x%02X (wheel %zu %s)", node_id, hub / 2,
                hub % 2 == 0 ? "outer" : "inner");
  return buf;
}

Expected<AxisSet> AxisSet::from_robot(const RobotDescription& robot) {
  AxisSet set;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const AxisDrive* drives[2] = {&robot.wheels[w].outer_axis, &robot.wheels[w].inner_axis};
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t hub = 2 * w + k;
      const int id = drives[k]->node_id;
      const std::string field =
          "wheels[" + std::to_string(w) + "]." + (k == 0 ? "outer" : "inner") + "_axis.node_id";
      if (id < 0 || id > cansimple::kNodeIdMax) {
        return Error{"CANSimple node ids are 0 to 63 (0x3F), got " + std::to_string(id), field};
      }
      if (set.hub_by_node_[static_cast<std::size_t>(id)] >= 0) {
        return Error{"node id " + std::to_string(id) + " is used by two axes", field};
      }
      set.hub_by_node_[static_cast<std::size_t>(id)] = static_cast<std::int8_t>(hub);
      set.axes_[hub].node_id = static_cast<std::uint8_t>(id);
      set.axes_[hub].label = axis_label(static_cast<std::uint8_t>(id), hub);
    }
  }
  return set;
}

std::optional<std::size_t> AxisSet::hub_of(std::uint8_t node_id) const {
  if (node_id > cansimple::kNodeIdMax) return std::nullopt;
  const int hub = hub_by_node_[node_id];
  if (hub < 0) return std::nullopt;
  return static_cast<std::size_t>(hub);
}

namespace {

struct Apply {
  AxisStatus& a;
  Nanoseconds now;
  void operator()(const cansimple::Heartbeat& h) const {
    a.heartbeat = h;
    a.heartbeat_at = now;
    a.has_heartbeat = true;
    ++a.heartbeats;
  }
  void operator()(const cansimple::EncoderEstimates& e) const {
    a.estimate = e;
    a.estimate_at = now;
    a.has_estimate = true;
    ++a.estimates;
  }
  void operator()(const cansimple::Iq& iq) const {
    a.iq = iq;
    a.has_iq = true;
  }
  void operator()(const cansimple::BusVoltageCurrent& b) const {
    a.bus = b;
    a.has_bus = true;
  }
  template <typename Other>
  void operator()(const Other&) const {}  // commands (another host?) and replies we ignore
};

}  // namespace

bool AxisSet::apply(const cansimple::Message& message, Nanoseconds now) {
  const auto hub = hub_of(message.node_id);
  if (!hub) {
    ++foreign_frames;
    return false;
  }
  std::visit(Apply{axes_[*hub], now}, message.body);
  return true;
}

void AxisSet::reset_observations() {
  for (auto& a : axes_) {
    const auto id = a.node_id;
    auto label = std::move(a.label);
    a = AxisStatus{};
    a.node_id = id;
    a.label = std::move(label);
  }
}

}  // namespace wheg::hardware
