#pragma once
// A websocket client, from the handshake on: reads messages (with the size limit), hands
// them to the dispatcher (slow ones to a worker lane), sends replies, events and the
// telemetry it subscribed to through its bounded send queue, keeps or gives up a reserve
// slot, and closes. All of its state is touched on its strand only.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <wheg/net/client_slots.hpp>
#include <wheg/net/dispatcher.hpp>
#include <wheg/net/protocol.hpp>
#include <wheg/net/send_queue.hpp>

#include "beast.hpp"
#include "shared_state.hpp"
#include "tick_frames.hpp"

namespace wheg::net::detail {

class WsConnection : public std::enable_shared_from_this<WsConnection> {
 public:
  // `kind`: the client slot ClientSlots::admit gave `id`, released when the client leaves.
  WsConnection(beast::tcp_stream&& stream, SharedState& shared, std::uint64_t id, AddressSlot slot,
               SlotKind kind);
  ~WsConnection();

  WsConnection(const WsConnection&) = delete;
  WsConnection& operator=(const WsConnection&) = delete;

  // Completes the upgrade `request` asked for.
  void run(http::request<http::string_body> request);

  // From the pump's strand.
  void pulse(Pulse pulse);
  // Any thread: send a close frame (going away) after the write in flight.
  void close_gracefully();
  // Any thread: this watcher's slot went to the control holder (ClientSlots::promote).
  void evict();
  // Any thread: drop the TCP connection now.
  void abort();

 private:
  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec);
  void reply_error(ErrorCode code, std::string field);
  void handle_message(const std::string& text);
  void run_slow(Parsed parsed, Clock::time_point now);
  void check_reserve(Clock::time_point now);
  void on_pulse(const Pulse& pulse);
  void enqueue(Text text, int slot);
  void do_write();
  void on_write(beast::error_code ec);
  void start_close(websocket::close_reason reason = websocket::close_code::going_away);
  void send_close();
  void drop(const std::string& reason);
  void finish();

  websocket::stream<beast::tcp_stream> ws_;
  SharedState& shared_;
  const std::uint64_t id_;
  AddressSlot slot_;
  SlotKind kind_;
  Clock::time_point accepted_at_{};
  websocket::close_reason close_reason_{websocket::close_code::going_away};
  http::request<http::string_body> request_;
  beast::flat_buffer buffer_;
  bool discarding_ = false;  // reading the rest of an oversized message

  SendQueue queue_;
  Clock::time_point write_started_{};

  bool accepted_ = false;
  bool registered_ = false;
  bool closing_ = false;
  bool dead_ = false;
  bool finished_ = false;

  Subscriptions subs_;
  std::array<Clock::time_point, kTelemetrySlots> next_due_{};
  std::array<std::uint64_t, kTelemetrySlots> last_seq_{};
};

}  // namespace wheg::net::detail
