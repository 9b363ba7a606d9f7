#pragma once
// Two pseudo-terminal pairs joined back to back by a thread: the emulator opens one slave,
// `wheg serve` the other, and the relay copies the bytes between the masters. So the two
// processes talk SLCAN as over one serial link, and the test can
//  - kill the emulator while serve's link stays up (the boards fall silent, the host's
//    adapter stays: a heartbeat loss, not a lost link),
//  - see what the host sent (decoded CANSimple frames, with arrival times).
// A new emulator on the same slave plays fresh boards behind the same adapter: the relay
// sends it the `O` that the host sent the first one (open_emulator_channel()).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/slcan.hpp>

namespace wheg::app::testing {

struct HostFrame {
  std::chrono::steady_clock::time_point at;
  hardware::cansimple::Message message;
};

class PtyRelay {
 public:
  PtyRelay();  // throws std::runtime_error when a pty cannot be made
  ~PtyRelay();
  PtyRelay(const PtyRelay&) = delete;
  PtyRelay& operator=(const PtyRelay&) = delete;

  const std::string& emulator_path() const { return emulator_.slave_path; }
  const std::string& host_path() const { return host_.slave_path; }

  // Host -> emulator bytes are dropped while false (no emulator to take them).
  void forward_to_emulator(bool on) { forward_.store(on); }
  // Sends the SLCAN open command to the emulator side.
  void open_emulator_channel();

  // Everything the host sent that decoded as CANSimple (firmware 0.5), oldest first.
  std::vector<HostFrame> host_frames() const;

 private:
  void run();
  void from_host(const char* data, std::size_t n);

  hardware::PtyPair emulator_;
  hardware::PtyPair host_;
  std::atomic<bool> forward_{true};
  std::atomic<bool> stop_{false};
  hardware::slcan::Parser parser_;
  mutable std::mutex mutex_;
  std::vector<HostFrame> frames_;
  std::thread thread_;
};

}  // namespace wheg::app::testing
