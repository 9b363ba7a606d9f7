#include <wheg/hardware/can_frame.hpp>

namespace wheg::hardware {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) out.push_back(kHex[(value >> (4 * i)) & 0xF]);
}

}  // namespace

CanFrame CanFrame::make(std::uint32_t id, std::uint8_t dlc,
                        const std::array<std::uint8_t, kCanMaxDlc>& data) {
  CanFrame f;
  f.id = id;
  f.extended = id > kStandardIdMax;
  f.dlc = dlc > kCanMaxDlc ? kCanMaxDlc : dlc;
  for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = data[i];
  return f;
}

CanFrame CanFrame::remote(std::uint32_t id, std::uint8_t dlc) {
  CanFrame f;
  f.id = id;
  f.extended = id > kStandardIdMax;
  f.rtr = true;
  f.dlc = dlc > kCanMaxDlc ? kCanMaxDlc : dlc;
  return f;
}

bool CanFrame::valid() const {
  if (id > (extended ? kExtendedIdMax : kStandardIdMax)) return false;
  if (dlc > kCanMaxDlc) return false;
  const std::size_t used = rtr ? 0 : dlc;
  for (std::size_t i = used; i < kCanMaxDlc; ++i) {
    if (data[i] != 0) return false;
  }
  return true;
}

std::string to_string(const CanFrame& frame) {
  std::string out;
  out.reserve(32);
  append_hex(out, frame.id, frame.extended ? 8 : 3);
  out.push_back('#');
  if (frame.rtr) {
    out.push_back('R');
    out.push_back(kHex[frame.dlc & 0xF]);
    return out;
  }
  for (std::size_t i = 0; i < frame.dlc && i < kCanMaxDlc; ++i) append_hex(out, frame.data[i], 2);
  return out;
}

}  // namespace wheg::hardware
