#pragma once
// Linux SocketCAN: a raw PF_CAN socket bound to one interface (can0 on the BeagleBone Blue,
// or slcan0 made by slcand). Bring the interface up first:
//   ip link set can0 up type can bitrate 1000000
// Bus-off and controller errors arrive as error frames and fail the bus.

#include <memory>
#include <optional>
#include <string>

#include <wheg/hardware/can_bus.hpp>

namespace wheg::hardware {

// Opens a raw CAN socket on `interface`. On a kernel without CAN support the error says so
// (and suggests slcan: with a USB adapter instead).
Expected<std::unique_ptr<CanBus>> open_socketcan(const std::string& interface);

}  // namespace wheg::hardware
