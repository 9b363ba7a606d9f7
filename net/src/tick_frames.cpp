// A snapshot's telemetry frames, encoded on first use (tick_frames.hpp).

#include "tick_frames.hpp"

namespace wheg::net::detail {

const Text& TickFrames::frame(std::size_t slot) {
  std::call_once(once_[slot], [&] {
    switch (static_cast<Stream>(slot)) {
      case Stream::state:
        frames_[slot] = std::make_shared<const std::string>(encode_state(*snapshot_));
        break;
      case Stream::controller:
        frames_[slot] = std::make_shared<const std::string>(encode_controller_frame(*snapshot_));
        break;
      default:
        frames_[slot] = std::make_shared<const std::string>(encode_contacts_frame(*snapshot_));
        break;
    }
  });
  return frames_[slot];
}

}  // namespace wheg::net::detail
