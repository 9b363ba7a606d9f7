#pragma once
// ODrive firmware 0.5.6 CANSimple as data: per command id its name, who sends the data frame,
// whether the host may ask for it by RTR, its length code and its signals. Written from
// ODrive's protocol documentation (docs/can-protocol.rst and its message table), independent
// of the codec in cansimple.cpp, so that a test can hold every frame either side sends
// against it (docs/hardware.md, section 10).

#include <cstdint>
#include <span>
#include <string_view>

#include <wheg/core/expected.hpp>
#include <wheg/hardware/can_frame.hpp>

namespace wheg::hardware::cansimple::spec {

enum class Sender { host, axis };
enum class Type { unsigned_int, signed_int, float32 };

struct Signal {
  std::string_view name;
  std::uint8_t start_bit = 0;  // little-endian (Intel) bit numbering: byte * 8 + bit
  std::uint8_t bits = 0;
  Type type = Type::unsigned_int;
  double factor = 1.0;  // physical value = raw * factor
};

struct MessageSpec {
  std::uint8_t cmd_id = 0;
  std::string_view name;
  Sender sender = Sender::host;  // who sends the data frame
  bool readable = false;         // the host may request it with an RTR frame of this dlc
  std::uint8_t dlc = 0;
  std::span<const Signal> signals;
};

// Every CANSimple message of firmware 0.5.6 (the CANopen ids 0x000 and 0x700 aside).
std::span<const MessageSpec> messages_0_5_6();
const MessageSpec* find_0_5_6(std::uint8_t cmd_id);
const Signal* find_signal(const MessageSpec& message, std::string_view name);

// The signal's physical value in a data frame.
double value_of(const Signal& signal, const CanFrame& frame);

// Checks one frame as `from` sent it: a standard id, a command id of the table, a data frame
// of a message `from` sends or (host only) an RTR of a readable one, the table's DLC, and
// every bit no signal covers zero. The error names the message and what differs.
Status check_frame(const CanFrame& frame, Sender from);

}  // namespace wheg::hardware::cansimple::spec
