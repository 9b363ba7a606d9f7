#pragma once
// One classic CAN 2.0 frame as a plain value: what every bus sends and receives and what
// the CANSimple codec turns into typed messages.

#include <array>
#include <cstdint>
#include <string>

namespace wheg::hardware {

inline constexpr std::uint32_t kStandardIdMax = 0x7FF;       // 11-bit identifier
inline constexpr std::uint32_t kExtendedIdMax = 0x1FFFFFFF;  // 29-bit identifier
inline constexpr std::uint8_t kCanMaxDlc = 8;

struct CanFrame {
  std::uint32_t id = 0;
  bool extended = false;  // 29-bit identifier
  bool rtr = false;       // remote request: no data bytes travel, only the length code
  std::uint8_t dlc = 0;   // 0..8
  std::array<std::uint8_t, kCanMaxDlc> data{};  // bytes past dlc are kept at zero

  bool operator==(const CanFrame&) const = default;

  // A data frame; bytes past `dlc` are zeroed.
  static CanFrame make(std::uint32_t id, std::uint8_t dlc,
                       const std::array<std::uint8_t, kCanMaxDlc>& data = {});
  static CanFrame remote(std::uint32_t id, std::uint8_t dlc = 0);

  // Identifier in range, dlc <= 8, and no data past dlc (nor any on a remote frame).
  bool valid() const;
};

// candump's compact form: "00C#0102030405060708", "1F334455#", "00C#R0" for remote frames.
std::string to_string(const CanFrame& frame);

}  // namespace wheg::hardware
