// A websocket client's reading, dispatch and writing (websocket_session.hpp).

#include "websocket_session.hpp"

#include <algorithm>
#include <utility>

namespace wheg::net::detail {
namespace {

// Past kMaxMessageBytes a message is read and thrown away (the client gets a too_large reply
// and stays connected); past this hard limit Beast fails the connection (close code 1009).
constexpr std::uint64_t kHardMessageLimit = std::uint64_t{16} * kMaxMessageBytes;
constexpr std::size_t kReadChunkBytes = 64 * 1024;
constexpr auto kIdleTimeout = std::chrono::seconds(60);

}  // namespace

WsConnection::WsConnection(beast::tcp_stream&& stream, SharedState& shared, std::uint64_t id,
                           AddressSlot slot, SlotKind kind)
    : ws_(std::move(stream)),
      shared_(shared),
      id_(id),
      slot_(std::move(slot)),
      kind_(kind),
      queue_(SendQueueLimits{shared.config.max_queue_frames, shared.config.max_queue_bytes}) {
  ++shared_.open_connections;
}

WsConnection::~WsConnection() {
  finish();
  shared_.slots.release(id_);
  --shared_.open_connections;
}

void WsConnection::run(http::request<http::string_body> request) {
  request_ = std::move(request);
  beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts from here
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = shared_.config.handshake_timeout;
  timeouts.idle_timeout = kIdleTimeout;
  timeouts.keep_alive_pings = true;
  ws_.set_option(timeouts);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
    response.set(http::field::server, "wheg");
    response.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
  }));
  ws_.read_message_max(kHardMessageLimit);
  ws_.write_buffer_bytes(64 * 1024);
  ws_.async_accept(request_,
                   [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void WsConnection::pulse(Pulse pulse) {
  asio::post(ws_.get_executor(),
             [self = shared_from_this(), pulse = std::move(pulse)] { self->on_pulse(pulse); });
}

void WsConnection::close_gracefully() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] { self->start_close(); });
}

void WsConnection::evict() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] {
    self->shared_.log("client " + std::to_string(self->id_) +
                      " closed: its slot went to the control holder");
    self->start_close({websocket::close_code::try_again_later,
                       "all client slots taken: this one went to the control holder"});
  });
}

void WsConnection::abort() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] { self->drop("server stopping"); });
}

void WsConnection::on_accept(beast::error_code ec) {
  if (ec) {
    shared_.log("websocket handshake failed: " + ec.message());
    return;
  }
  accepted_ = true;
  ++shared_.counters.clients_total;
  // With a token, only clients that presented it got this far (HttpConnection::upgrade).
  if (!shared_.config.token.empty()) shared_.dispatcher.authenticate(id_);
  shared_.add(id_, shared_from_this());
  registered_ = true;
  accepted_at_ = Clock::now();
  if (shared_.stopping) {
    start_close();
  } else if (!shared_.slots.kind(id_)) {
    // Evicted for the control holder before its handshake ended.
    start_close({websocket::close_code::try_again_later,
                 "all client slots taken: this one went to the control holder"});
  }
  do_read();
}

void WsConnection::do_read() {
  ws_.async_read_some(
      buffer_, kReadChunkBytes,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void WsConnection::on_read(beast::error_code ec) {
  if (ec) {
    // Peer closed, socket dropped, timeout, or a protocol violation Beast will not pass
    // (invalid UTF-8 in a text frame, a frame past the hard limit): the connection ends.
    finish();
    return;
  }
  if (dead_) return;
  // Any message renews the holder's lease, here before a queue for the worker can delay it.
  if (ws_.is_message_done()) shared_.dispatcher.heard(id_, Clock::now());
  if (discarding_) {
    buffer_.clear();
    if (ws_.is_message_done()) {
      discarding_ = false;
      reply_error(ErrorCode::too_large, "message");
    }
    do_read();
    return;
  }
  if (buffer_.size() > kMaxMessageBytes) {
    buffer_.clear();
    if (ws_.is_message_done()) {
      reply_error(ErrorCode::too_large, "message");
    } else {
      discarding_ = true;
    }
    do_read();
    return;
  }
  if (!ws_.is_message_done()) {
    do_read();
    return;
  }
  ++shared_.counters.messages_in;
  if (ws_.got_binary()) {
    buffer_.clear();
    reply_error(ErrorCode::binary_frame, "");
  } else {
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.clear();
    handle_message(text);
  }
  do_read();
}

void WsConnection::reply_error(ErrorCode code, std::string field) {
  std::string message =
      code == ErrorCode::too_large
          ? "messages are limited to " + std::to_string(kMaxMessageBytes) + " bytes"
          : "wheg.v1 messages are JSON text frames";
  enqueue(std::make_shared<const std::string>(
              encode_error({}, {}, ProtocolError{code, std::move(message), std::move(field)})),
          -1);
}

void WsConnection::handle_message(const std::string& text) {
  Parsed parsed = parse_request(text);
  const auto now = Clock::now();
  if (parsed.ok() && Dispatcher::needs_worker(*parsed.request)) {
    run_slow(std::move(parsed), now);
    return;
  }
  auto reply =
      std::make_shared<const std::string>(shared_.dispatcher.handle(id_, parsed, &subs_, now));
  if (parsed.ok()) {
    if (const auto* op = std::get_if<SubscribeOp>(&*parsed.request)) {
      // First frame of a new subscription goes out with the next pulse.
      for (const Stream s : op->streams) {
        const auto slot = static_cast<std::size_t>(s);
        if (slot < kTelemetrySlots) {
          next_due_[slot] = now;
          last_seq_[slot] = 0;
        }
      }
    }
  }
  enqueue(std::move(reply), -1);
}

// On a worker: the control holder's lane, or the watchers' (busy when its caps are full).
void WsConnection::run_slow(Parsed parsed, Clock::time_point now) {
  const bool holder = shared_.dispatcher.control_holder() == id_;
  const auto lane = shared_.slow_gate.enter(id_, holder);
  if (!lane) {
    enqueue(std::make_shared<const std::string>(encode_error(
                parsed.id, parsed.op, ProtocolError{ErrorCode::busy, lane.error().message, ""})),
            -1);
    return;
  }
  auto& worker = *lane == SlowLane::holder ? shared_.holder_worker : shared_.watcher_worker;
  asio::post(worker, [self = shared_from_this(), parsed = std::move(parsed), now, l = *lane] {
    auto reply = std::make_shared<const std::string>(
        self->shared_.dispatcher.handle(self->id_, parsed, nullptr, now));
    self->shared_.slow_gate.leave(self->id_, l);
    asio::post(self->ws_.get_executor(), [self, reply] { self->enqueue(reply, -1); });
  });
}

// A client in the reserve must take control within the grace period; once it holds
// control it moves into the watchers' pool, closing the oldest watcher if it is full.
void WsConnection::check_reserve(Clock::time_point now) {
  if (kind_ != SlotKind::reserve) return;
  if (shared_.dispatcher.control_holder() == id_) {
    kind_ = SlotKind::watcher;
    const auto evicted = shared_.slots.promote(id_);
    if (!evicted) return;
    if (auto other = shared_.find(*evicted)) other->evict();
    return;
  }
  if (now - accepted_at_ < shared_.config.reserve_grace) return;
  shared_.log("client " + std::to_string(id_) + " closed: it did not take control within " +
              std::to_string(shared_.config.reserve_grace.count()) + " ms of a reserve slot");
  // Free the reserve now, not when the peer answers the close.
  shared_.slots.release(id_);
  start_close({websocket::close_code::policy_error,
               "every watcher slot is taken; the reserve is kept for the client that "
               "takes control"});
}

void WsConnection::on_pulse(const Pulse& pulse) {
  if (dead_ || closing_ || !accepted_) return;
  const auto now = Clock::now();
  check_reserve(now);
  if (closing_) return;
  if (queue_.writing() && now - write_started_ > shared_.config.write_stall_timeout) {
    ++shared_.counters.slow_disconnects;
    drop("not reading: no write progress for " +
         std::to_string(shared_.config.write_stall_timeout.count()) + " ms");
    return;
  }
  if (pulse.tick) {
    for (std::size_t slot = 0; slot < kTelemetrySlots; ++slot) {
      const double rate = subs_.rate_hz[slot];
      if (rate <= 0.0 || pulse.tick->seq() == last_seq_[slot] || now < next_due_[slot]) {
        continue;
      }
      last_seq_[slot] = pulse.tick->seq();
      const auto period =
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
      // Due times advance by the period (so the average rate is the one asked for) but
      // never lag behind now (so a pause or a slow loop does not cause a burst later).
      next_due_[slot] = std::max(next_due_[slot] + period, now);
      enqueue(pulse.tick->frame(slot), static_cast<int>(slot));
      if (dead_) return;
    }
  }
  if (pulse.events && subs_.has(Stream::events)) {
    for (const auto& frame : *pulse.events) {
      enqueue(frame, -1);
      if (dead_) return;
    }
  }
}

// slot: 0..2 for telemetry (a waiting frame of the same slot is replaced), -1 otherwise.
void WsConnection::enqueue(Text text, int slot) {
  if (dead_ || closing_ || !text) return;
  switch (queue_.push(std::move(text), slot < 0 ? SendQueue::kNoSlot : slot)) {
    case SendQueue::Push::replaced:
      ++shared_.counters.telemetry_dropped;
      return;
    case SendQueue::Push::over_limit:
      ++shared_.counters.slow_disconnects;
      drop("send queue over its limit");
      return;
    case SendQueue::Push::appended:
      break;
  }
  if (!queue_.writing()) do_write();
}

void WsConnection::do_write() {
  write_started_ = Clock::now();
  ws_.text(true);
  ws_.async_write(
      asio::buffer(queue_.begin_write()),
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
}

void WsConnection::on_write(beast::error_code ec) {
  if (ec) {
    queue_.abandon_write();
    drop("write failed: " + ec.message());
    return;
  }
  ++shared_.counters.frames_out;
  queue_.end_write();
  if (dead_) return;
  if (closing_) {
    send_close();
    return;
  }
  if (!queue_.empty()) do_write();
}

void WsConnection::start_close(websocket::close_reason reason) {
  if (dead_ || closing_) return;
  closing_ = true;
  close_reason_ = std::move(reason);
  // Keep only the frame being written; a close frame follows it.
  queue_.keep_in_flight_only();
  if (!accepted_) {
    drop("closing before the handshake finished");
    return;
  }
  if (!queue_.writing()) send_close();
}

void WsConnection::send_close() {
  ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code ec) {
    // The pending read ends when the peer answers; if it cannot, drop it.
    if (ec) self->drop("close failed: " + ec.message());
  });
}

void WsConnection::drop(const std::string& reason) {
  if (dead_) return;
  dead_ = true;
  shared_.log("client " + std::to_string(id_) + " dropped: " + reason);
  queue_.clear();
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
  beast::get_lowest_layer(ws_).close();
}

// Once per connection, on its strand or from the destructor.
void WsConnection::finish() {
  if (finished_) return;
  finished_ = true;
  if (!registered_) return;
  shared_.remove(id_);
  shared_.dispatcher.disconnected(id_, Clock::now());
}

}  // namespace wheg::net::detail
