#pragma once
// The pump: every pump period, on a strand of its own, it expires the control lease, takes
// the session's latest snapshot and new events, and posts them to every websocket client
// (or, when nothing is new, a housekeeping pulse at least every 100 ms).

#include <cstdint>
#include <memory>

#include "beast.hpp"
#include "shared_state.hpp"
#include "tick_frames.hpp"

namespace wheg::net::detail {

class TelemetryPump {
 public:
  TelemetryPump(asio::io_context& ioc, SharedState& shared);

  // Starts pumping (on the timer's strand).
  void start();
  // Any thread: stops pumping.
  void stop();

 private:
  void schedule();
  void pump_once();

  SharedState& shared_;
  asio::steady_timer timer_;
  // On the timer's strand.
  Clock::time_point next_pump_{};
  Clock::time_point last_pulse_{};
  std::shared_ptr<TickFrames> tick_;
  std::uint64_t event_cursor_ = 0;
};

}  // namespace wheg::net::detail
