// The pump that fans the session's snapshots and events out (telemetry_pump.hpp).

#include "telemetry_pump.hpp"

#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <wheg/net/protocol.hpp>

#include "websocket_session.hpp"

namespace wheg::net::detail {
namespace {

constexpr auto kHousekeepingPeriod = std::chrono::milliseconds(100);

}  // namespace

TelemetryPump::TelemetryPump(asio::io_context& ioc, SharedState& shared)
    : shared_(shared), timer_(asio::make_strand(ioc)) {}

void TelemetryPump::start() {
  asio::dispatch(timer_.get_executor(), [this] {
    next_pump_ = Clock::now();
    schedule();
  });
}

void TelemetryPump::stop() {
  asio::post(timer_.get_executor(), [this] { timer_.cancel(); });
}

void TelemetryPump::schedule() {
  timer_.expires_at(next_pump_);
  timer_.async_wait([this](beast::error_code ec) {
    if (ec || shared_.stopping) return;
    pump_once();
    const auto now = Clock::now();
    next_pump_ += shared_.config.pump_period;
    if (next_pump_ < now) next_pump_ = now + shared_.config.pump_period;
    schedule();
  });
}

void TelemetryPump::pump_once() {
  Pulse pulse;
  bool fresh = false;
  try {
    shared_.dispatcher.expire_lease(Clock::now());
    if (auto snapshot = shared_.session.latest()) {
      if (!tick_ || tick_->snapshot() != snapshot.get()) {
        tick_ = std::make_shared<TickFrames>(std::move(snapshot));
        fresh = true;
      }
    }
    const EventBatch batch = shared_.session.events_after(event_cursor_, 64);
    if (!batch.events.empty()) {
      auto frames = std::make_shared<std::vector<Text>>();
      std::uint64_t missed = batch.missed;
      for (const auto& event : batch.events) {
        frames->push_back(std::make_shared<const std::string>(encode_event_frame(event, missed)));
        missed = 0;
        event_cursor_ = event.seq;
      }
      pulse.events = std::move(frames);
      fresh = true;
    }
  } catch (const std::exception& e) {
    shared_.log(std::string("telemetry pump: session failed: ") + e.what());
    return;
  }
  const auto now = Clock::now();
  if (!fresh && now - last_pulse_ < kHousekeepingPeriod) return;
  last_pulse_ = now;
  pulse.tick = tick_;
  for (const auto& client : shared_.client_list()) client->pulse(pulse);
}

}  // namespace wheg::net::detail
