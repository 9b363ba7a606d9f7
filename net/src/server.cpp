// The sockets: a listener, an HTTP connection per TCP connection (static files, or the
// upgrade to a websocket), a websocket connection per client, and a pump that fans the
// session's snapshots and events out. The only translation unit that includes Beast.
//
// Each connection runs on its own strand. The pump runs on another strand and only posts to
// the connections; two worker threads (the control holder's, everyone else's) run the
// session calls that may block and post the replies back. So a connection's state is only
// ever touched on its strand.

#include <algorithm>
#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

// GCC's -Wnull-dereference fires inside Asio's scheduler after inlining (a flow warning that
// SYSTEM include paths do not silence); it is Asio's code, so it is silenced for Boost only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio/dispatch.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#pragma GCC diagnostic pop

#include <wheg/net/client_slots.hpp>
#include <wheg/net/dispatcher.hpp>
#include <wheg/net/http_limits.hpp>
#include <wheg/net/protocol.hpp>
#include <wheg/net/request_guard.hpp>
#include <wheg/net/send_queue.hpp>
#include <wheg/net/server.hpp>
#include <wheg/net/slow_requests.hpp>
#include <wheg/net/static_files.hpp>
#include <wheg/net/token.hpp>

namespace wheg::net {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using Text = std::shared_ptr<const std::string>;

// Past kMaxMessageBytes a message is read and thrown away (the client gets a too_large reply
// and stays connected); past this hard limit Beast fails the connection (close code 1009).
constexpr std::uint64_t kHardMessageLimit = std::uint64_t{16} * kMaxMessageBytes;
constexpr std::size_t kReadChunkBytes = 64 * 1024;
constexpr std::size_t kTelemetrySlots = 3;  // state, controller, contacts
constexpr auto kHousekeepingPeriod = std::chrono::milliseconds(100);
constexpr auto kIdleTimeout = std::chrono::seconds(60);
constexpr HttpLimits kHttpLimits{};
// After refusing a request that was not read to its end, what the client still sends is
// read and dropped for this long (or up to this many bytes) before closing.
constexpr auto kLingerTime = std::chrono::seconds(1);
constexpr std::size_t kLingerBytes = std::size_t{1} << 20;

std::string_view view(beast::string_view text) {
  return {text.data(), text.size()};
}

struct Counters {
  std::atomic<std::uint64_t> connections{0};
  std::atomic<std::uint64_t> clients_total{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> messages_in{0};
  std::atomic<std::uint64_t> frames_out{0};
  std::atomic<std::uint64_t> telemetry_dropped{0};
  std::atomic<std::uint64_t> slow_disconnects{0};
};

// One snapshot's telemetry frames, each encoded once, by the first connection that sends it.
class TickFrames {
 public:
  explicit TickFrames(std::shared_ptr<const Snapshot> snapshot) : snapshot_(std::move(snapshot)) {}

  std::uint64_t seq() const { return snapshot_->seq; }
  const Snapshot* snapshot() const { return snapshot_.get(); }

  const Text& frame(std::size_t slot) {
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

 private:
  std::shared_ptr<const Snapshot> snapshot_;
  std::array<std::once_flag, kTelemetrySlots> once_;
  std::array<Text, kTelemetrySlots> frames_;
};

// What the pump hands every connection: the current tick (maybe unchanged) and new events.
struct Pulse {
  std::shared_ptr<TickFrames> tick;
  std::shared_ptr<const std::vector<Text>> events;
};

class WsConnection;
class HttpConnection;

// Everything the connections share; owned by Server::Impl and outliving every connection.
struct Shared {
  Shared(Session& s, ServerConfig c, asio::thread_pool& holder, asio::thread_pool& watchers)
      : session(s),
        config(std::move(c)),
        dispatcher(s, config.token,
                   config.data_root.empty() ? std::string() : std::string(kDataPrefix),
                   config.control_lease),
        slow_gate(SlowRequestLimits{config.max_pending_worker_ops, config.max_pending_per_client}),
        slots(ClientSlotLimits{config.max_clients, config.reserve_clients}),
        holder_worker(holder),
        watcher_worker(watchers) {}

  Session& session;
  const ServerConfig config;
  Dispatcher dispatcher;
  AccessPolicy policy;  // set by Server::start() before any connection
  SlowRequestGate slow_gate;
  ClientSlots slots;  // websocket slots: the watchers' and the reserve for the holder
  // Slow requests run here, the control holder's apart from everyone else's (finding 9).
  asio::thread_pool& holder_worker;
  asio::thread_pool& watcher_worker;
  Counters counters;
  std::atomic<bool> stopping{false};
  std::atomic<std::size_t> open_connections{0};
  std::atomic<std::uint64_t> next_client_id{1};

  std::mutex mutex;
  std::map<std::uint64_t, std::weak_ptr<WsConnection>> clients;
  std::map<std::string, std::size_t> per_address;  // open connections by peer address
  // HTTP connections waiting for a request head, oldest first (by their ticket): when every
  // TCP slot is taken, the oldest gives its slot to the newcomer.
  std::map<std::uint64_t, std::weak_ptr<HttpConnection>> awaiting_head;
  std::uint64_t next_ticket = 1;  // under mutex

  // One more connection from `address` unless it has its limit already.
  bool take_address(const std::string& address) {
    const std::lock_guard lock(mutex);
    std::size_t& count = per_address[address];
    if (count >= config.max_connections_per_address) return false;
    ++count;
    return true;
  }
  void release_address(const std::string& address) {
    const std::lock_guard lock(mutex);
    const auto it = per_address.find(address);
    if (it != per_address.end() && --it->second == 0) per_address.erase(it);
  }

  std::uint64_t await_head(const std::shared_ptr<HttpConnection>& connection) {
    const std::lock_guard lock(mutex);
    const std::uint64_t ticket = next_ticket++;
    awaiting_head[ticket] = connection;
    return ticket;
  }
  void head_arrived(std::uint64_t ticket) {
    const std::lock_guard lock(mutex);
    awaiting_head.erase(ticket);
  }
  // The connection that has waited longest for a request head, taken off the list.
  std::shared_ptr<HttpConnection> oldest_awaiting_head() {
    const std::lock_guard lock(mutex);
    while (!awaiting_head.empty()) {
      auto strong = awaiting_head.begin()->second.lock();
      awaiting_head.erase(awaiting_head.begin());
      if (strong) return strong;
    }
    return nullptr;
  }

  void log(std::string_view text) const {
    if (config.log) config.log(text);
  }

  void add(std::uint64_t id, const std::shared_ptr<WsConnection>& connection) {
    const std::lock_guard lock(mutex);
    clients[id] = connection;
  }
  void remove(std::uint64_t id) {
    const std::lock_guard lock(mutex);
    clients.erase(id);
  }
  std::shared_ptr<WsConnection> find(std::uint64_t id) {
    const std::lock_guard lock(mutex);
    const auto it = clients.find(id);
    return it == clients.end() ? nullptr : it->second.lock();
  }
  std::size_t client_count() {
    const std::lock_guard lock(mutex);
    return clients.size();
  }
  std::vector<std::shared_ptr<WsConnection>> client_list() {
    std::vector<std::shared_ptr<WsConnection>> out;
    const std::lock_guard lock(mutex);
    out.reserve(clients.size());
    for (const auto& [id, weak] : clients) {
      if (auto strong = weak.lock()) out.push_back(std::move(strong));
    }
    return out;
  }
};

// A non-loopback peer's share of the per-address limit, held by its connection (moved from
// the HTTP connection to the websocket on upgrade); empty for loopback peers.
class AddressSlot {
 public:
  AddressSlot() = default;
  AddressSlot(Shared& shared, std::string address)
      : shared_(&shared), address_(std::move(address)) {}
  AddressSlot(AddressSlot&& other) noexcept
      : shared_(std::exchange(other.shared_, nullptr)), address_(std::move(other.address_)) {}
  AddressSlot& operator=(AddressSlot&&) = delete;
  AddressSlot(const AddressSlot&) = delete;
  AddressSlot& operator=(const AddressSlot&) = delete;
  ~AddressSlot() {
    if (shared_) shared_->release_address(address_);
  }

 private:
  Shared* shared_ = nullptr;
  std::string address_;
};

// ---------------------------------------------------------------------------------------

class WsConnection : public std::enable_shared_from_this<WsConnection> {
 public:
  // `kind`: the client slot ClientSlots::admit gave `id`, released when the client leaves.
  WsConnection(beast::tcp_stream&& stream, Shared& shared, std::uint64_t id, AddressSlot slot,
               SlotKind kind)
      : ws_(std::move(stream)),
        shared_(shared),
        id_(id),
        slot_(std::move(slot)),
        kind_(kind),
        queue_(SendQueueLimits{shared.config.max_queue_frames, shared.config.max_queue_bytes}) {
    ++shared_.open_connections;
  }

  ~WsConnection() {
    finish();
    shared_.slots.release(id_);
    --shared_.open_connections;
  }

  WsConnection(const WsConnection&) = delete;
  WsConnection& operator=(const WsConnection&) = delete;

  void run(http::request<http::string_body> request) {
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

  // From the pump's strand.
  void pulse(Pulse pulse) {
    asio::post(ws_.get_executor(),
               [self = shared_from_this(), pulse = std::move(pulse)] { self->on_pulse(pulse); });
  }

  // Any thread: send a close frame (going away) after the write in flight.
  void close_gracefully() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] { self->start_close(); });
  }

  // Any thread: this watcher's slot went to the control holder (ClientSlots::promote).
  void evict() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
      self->shared_.log("client " + std::to_string(self->id_) +
                        " closed: its slot went to the control holder");
      self->start_close({websocket::close_code::try_again_later,
                         "all client slots taken: this one went to the control holder"});
    });
  }

  // Any thread: drop the TCP connection now.
  void abort() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] { self->drop("server stopping"); });
  }

 private:
  void on_accept(beast::error_code ec) {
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

  void do_read() {
    ws_.async_read_some(
        buffer_, kReadChunkBytes,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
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

  void reply_error(ErrorCode code, std::string field) {
    std::string message =
        code == ErrorCode::too_large
            ? "messages are limited to " + std::to_string(kMaxMessageBytes) + " bytes"
            : "wheg.v1 messages are JSON text frames";
    enqueue(std::make_shared<const std::string>(
                encode_error({}, {}, ProtocolError{code, std::move(message), std::move(field)})),
            -1);
  }

  void handle_message(const std::string& text) {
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
  void run_slow(Parsed parsed, Clock::time_point now) {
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
  void check_reserve(Clock::time_point now) {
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

  void on_pulse(const Pulse& pulse) {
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
  void enqueue(Text text, int slot) {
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

  void do_write() {
    write_started_ = Clock::now();
    ws_.text(true);
    ws_.async_write(
        asio::buffer(queue_.begin_write()),
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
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

  void start_close(websocket::close_reason reason = websocket::close_code::going_away) {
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

  void send_close() {
    ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code ec) {
      // The pending read ends when the peer answers; if it cannot, drop it.
      if (ec) self->drop("close failed: " + ec.message());
    });
  }

  void drop(const std::string& reason) {
    if (dead_) return;
    dead_ = true;
    shared_.log("client " + std::to_string(id_) + " dropped: " + reason);
    queue_.clear();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).close();
  }

  // Once per connection, on its strand or from the destructor.
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (!registered_) return;
    shared_.remove(id_);
    shared_.dispatcher.disconnected(id_, Clock::now());
  }

  websocket::stream<beast::tcp_stream> ws_;
  Shared& shared_;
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

// ---------------------------------------------------------------------------------------

class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket&& socket, Shared& shared, AddressSlot slot)
      : stream_(std::move(socket)),
        shared_(shared),
        slot_(std::move(slot)),
        throttle_(shared.config.max_token_failures, shared.config.token_failure_delay),
        delay_timer_(stream_.get_executor()) {
    ++shared_.open_connections;
    beast::error_code ec;
    const auto peer = stream_.socket().remote_endpoint(ec);
    if (!ec) peer_ = peer.address().to_string() + ":" + std::to_string(peer.port());
  }
  ~HttpConnection() {
    if (ticket_ != 0) shared_.head_arrived(ticket_);
    --shared_.open_connections;
  }

  // Any thread: every TCP slot is taken and this connection has waited longest for a
  // request head (a trickling socket, or an idle keep-alive): it gives its slot up.
  void cut() {
    asio::post(stream_.get_executor(), [self = shared_from_this()] {
      self->ticket_ = 0;  // taken off the list already
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      self->stream_.close();
    });
  }

  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  void run() {
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
  }

 private:
  void do_read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(kHttpLimits.header_bytes));
    parser_->body_limit(kHttpLimits.body_bytes);
    stream_.expires_after(shared_.config.header_timeout);
    ticket_ = shared_.await_head(shared_from_this());
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ticket_ != 0) shared_.head_arrived(std::exchange(ticket_, 0));
    if (ec == http::error::end_of_stream) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    if (const HttpOverflow overflow = overflow_of(ec); overflow != HttpOverflow::none) {
      ++shared_.counters.http_requests;
      refuse_oversized(overflow);
      return;
    }
    if (ec) return;  // timeout, reset, or not HTTP: just close
    ++shared_.counters.http_requests;
    if (const auto target = view(parser_->get().target());
        check_target(target, kHttpLimits) != HttpOverflow::none) {
      refuse_oversized(HttpOverflow::target);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    // Every route: a page reached through a name that resolves here (DNS rebinding) is not.
    if (const auto reason = refuse_host(shared_.policy, view(request[http::field::host]))) {
      shared_.log("refused a request: " + *reason);
      respond(request, http::status::forbidden, *reason + "\n");
      return;
    }
    if (websocket::is_upgrade(request)) {
      upgrade(std::move(request));
      return;
    }
    serve(request);
  }

  // Which limit a failed read passed, from the parser's error and the head it had so far.
  HttpOverflow overflow_of(beast::error_code ec) const {
    if (ec == http::error::body_limit) return HttpOverflow::body;
    if (ec != http::error::header_limit) return HttpOverflow::none;
    const auto data = buffer_.cdata();
    return classify_long_head(std::string_view(static_cast<const char*>(data.data()), data.size()),
                              kHttpLimits);
  }

  // 414, 431 or 413 with the limit, then the connection ends (the rest of the request is
  // not worth reading, and its end cannot be found reliably).
  void refuse_oversized(HttpOverflow overflow) {
    const HttpRefusal refusal = refusal_for(overflow, kHttpLimits);
    http::response<http::string_body> response{static_cast<http::status>(refusal.status), 11};
    response.set(http::field::server, "wheg");
    response.set(http::field::content_type, "text/plain; charset=utf-8");
    response.set("X-Content-Type-Options", "nosniff");
    response.keep_alive(false);
    response.body() = refusal.body;
    response.prepare_payload();
    linger_ = true;
    send(std::move(response));
  }

  // Closing a socket with unread bytes sends a TCP reset, and a reset can destroy the answer
  // before the client reads it; so stop sending, and drop what still comes for a moment.
  void linger() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    stream_.expires_after(kLingerTime);
    drain(0);
  }

  void drain(std::size_t dropped) {
    buffer_.clear();
    stream_.async_read_some(
        buffer_.prepare(kReadChunkBytes),
        [self = shared_from_this(), dropped](beast::error_code ec, std::size_t n) {
          if (!ec && dropped + n < kLingerBytes) self->drain(dropped + n);
        });
  }

  static bool offers_subprotocol(const http::request<http::string_body>& request) {
    const std::string_view offered = view(request[http::field::sec_websocket_protocol]);
    std::size_t start = 0;
    while (start <= offered.size()) {
      const auto end = std::min(offered.find(',', start), offered.size());
      std::string_view token = offered.substr(start, end - start);
      while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) {
        token.remove_prefix(1);
      }
      while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) {
        token.remove_suffix(1);
      }
      if (token == kSubprotocol) return true;
      start = end + 1;
    }
    return false;
  }

  static std::optional<std::string_view> origin_of(
      const http::request<http::string_body>& request) {
    const auto it = request.find(http::field::origin);
    if (it == request.end()) return std::nullopt;
    return view(it->value());
  }

  void upgrade(http::request<http::string_body>&& request) {
    const std::string_view target = view(request.target());
    const std::string_view path = target.substr(0, target.find('?'));
    if (path != "/ws") {
      respond(request, http::status::not_found, "no websocket endpoint here; use /ws\n");
      return;
    }
    if (shared_.stopping) {
      respond(request, http::status::service_unavailable, "server stopping\n");
      return;
    }
    // Browsers send any page's websocket to any server: the Origin says whose page it is.
    if (const auto reason =
            refuse_origin(shared_.policy, view(request[http::field::host]), origin_of(request))) {
      shared_.log("refused a websocket: " + *reason);
      respond(request, http::status::forbidden, *reason + "\n");
      return;
    }
    if (!authorized(request)) return;
    if (!offers_subprotocol(request)) {
      respond(request, http::status::bad_request,
              "websocket subprotocol " + std::string(kSubprotocol) + " required\n");
      return;
    }
    const std::uint64_t id = shared_.next_client_id++;
    const auto kind = shared_.slots.admit(id);
    if (!kind) {
      respond(request, http::status::service_unavailable,
              "too many clients: every watcher slot and the reserve kept for the control "
              "holder are taken\n");
      return;
    }
    std::make_shared<WsConnection>(std::move(stream_), shared_, id, std::move(slot_), *kind)
        ->run(std::move(request));
  }

  void serve(const http::request<http::string_body>& request) {
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      http::response<http::string_body> response{http::status::method_not_allowed,
                                                 request.version()};
      response.set(http::field::allow, "GET, HEAD");
      finish_text(response, request, "only GET and HEAD\n");
      send(std::move(response));
      return;
    }
    if (is_data_target(view(request.target()))) {
      if (authorized(request)) serve_data(request);
      return;
    }
    if (const std::string_view target = view(request.target());
        target.substr(0, target.find('?')) == "/ws") {
      // A plain GET of the websocket's URL: how a page learns whether its token is right.
      if (authorized(request)) {
        respond(request, http::status::upgrade_required, "a websocket endpoint\n");
      }
      return;
    }
    if (shared_.config.web_root.empty()) {
      respond(request, http::status::not_found, "no web root configured\n");
      return;
    }
    const StaticLookup lookup =
        resolve_static_path(shared_.config.web_root, view(request.target()));
    if (refused(request, lookup, "not found\n")) return;
    send_file(request, lookup.file, mime_type(lookup.file.filename().string()), "");
  }

  // True when the server needs no token or the request presents it. Otherwise the request
  // is answered 401: at once without a token, after the throttle's delay with a wrong one
  // (closing the connection after the last failure allowed), and false is returned.
  bool authorized(const http::request<http::string_body>& request) {
    const std::string& token = shared_.config.token;
    if (token.empty()) return true;
    const auto given =
        presented_token(view(request.target()), view(request[http::field::authorization]));
    if (given && same_token(*given, token)) return true;
    if (!given) {
      refuse_token(request.version(), request.keep_alive(),
                   "this server needs a token: open the URL wheg serve printed "
                   "(.../?token=...), or send ?token= or Authorization: Bearer\n");
      return false;
    }
    const TokenThrottle::Verdict verdict = throttle_.fail();
    shared_.log("wrong token from " + peer_ + " (failure " + std::to_string(verdict.failures) +
                " on this connection" + (verdict.close ? ", closing it)" : ")"));
    const unsigned version = request.version();
    const bool keep_alive = request.keep_alive() && !verdict.close;
    delay_timer_.expires_after(verdict.delay);
    delay_timer_.async_wait([self = shared_from_this(), version, keep_alive](beast::error_code ec) {
      if (!ec) self->refuse_token(version, keep_alive, "wrong token\n");
    });
    return false;
  }

  void refuse_token(unsigned version, bool keep_alive, std::string text) {
    http::response<http::string_body> response{http::status::unauthorized, version};
    response.set(http::field::server, "wheg");
    response.set(http::field::content_type, "text/plain; charset=utf-8");
    response.set(http::field::cache_control, "no-cache");
    response.set(http::field::www_authenticate, "Bearer realm=\"wheg\"");
    response.set("X-Content-Type-Options", "nosniff");
    response.keep_alive(keep_alive);
    response.body() = std::move(text);
    response.prepare_payload();
    send(std::move(response));
  }

  // Answers a lookup that found nothing to send (true), with the reason except for a miss,
  // whose body the route chooses; false when there is a file to send.
  bool refused(const http::request<http::string_body>& request, const StaticLookup& lookup,
               const std::string& not_found_body) {
    switch (lookup.result) {
      case StaticLookup::Result::bad_request:
        respond(request, http::status::bad_request, lookup.reason + "\n");
        return true;
      case StaticLookup::Result::forbidden:
        respond(request, http::status::forbidden, lookup.reason + "\n");
        return true;
      case StaticLookup::Result::not_found:
        respond(request, http::status::not_found, not_found_body);
        return true;
      case StaticLookup::Result::found:
        break;
    }
    return false;
  }

  // GET /data/<file>.csv: a recording, as an attachment; GET /data/: the listing (JSON).
  void serve_data(const http::request<http::string_body>& request) {
    if (shared_.config.data_root.empty()) {
      respond(request, http::status::not_found,
              "recordings are not served: the server has no data folder\n");
      return;
    }
    const StaticLookup lookup = resolve_data_path(shared_.config.data_root, view(request.target()));
    if (refused(request, lookup, lookup.reason + "\n")) return;
    if (lookup.listing) {
      std::string listing = data_listing_json(shared_.config.data_root);
      if (request.method() == http::verb::head) {
        http::response<http::empty_body> response{http::status::ok, request.version()};
        set_common(response, request, "application/json");
        response.content_length(listing.size());
        send(std::move(response));
        return;
      }
      http::response<http::string_body> response{http::status::ok, request.version()};
      set_common(response, request, "application/json");
      response.body() = std::move(listing);
      response.prepare_payload();
      send(std::move(response));
      return;
    }
    // The name is a plain csv name (letters, digits, '.', '_', '-'): no quoting needed.
    send_file(request, lookup.file, mime_type(lookup.file.filename().string()),
              "attachment; filename=\"" + lookup.file.filename().string() + "\"");
  }

  void send_file(const http::request<http::string_body>& request, const std::filesystem::path& file,
                 std::string_view type, const std::string& disposition) {
    beast::error_code ec;
    http::file_body::value_type body;
    body.open(file.c_str(), beast::file_mode::scan, ec);
    if (ec) {
      respond(request, http::status::not_found, "not found\n");
      return;
    }
    const auto size = body.size();
    if (request.method() == http::verb::head) {
      http::response<http::empty_body> response{http::status::ok, request.version()};
      set_common(response, request, type);
      if (!disposition.empty()) response.set(http::field::content_disposition, disposition);
      response.content_length(size);
      send(std::move(response));
      return;
    }
    http::response<http::file_body> response{std::piecewise_construct,
                                             std::make_tuple(std::move(body)),
                                             std::make_tuple(http::status::ok, request.version())};
    set_common(response, request, type);
    if (!disposition.empty()) response.set(http::field::content_disposition, disposition);
    response.content_length(size);
    send(std::move(response));
  }

  template <typename Body>
  static void set_common(http::response<Body>& response,
                         const http::request<http::string_body>& request, std::string_view type) {
    response.set(http::field::server, "wheg");
    response.set(http::field::content_type, beast::string_view(type.data(), type.size()));
    response.set(http::field::cache_control, "no-cache");
    response.set("X-Content-Type-Options", "nosniff");
    response.keep_alive(request.keep_alive());
  }

  static void finish_text(http::response<http::string_body>& response,
                          const http::request<http::string_body>& request, std::string text) {
    set_common(response, request, "text/plain; charset=utf-8");
    response.body() = std::move(text);
    response.prepare_payload();
  }

  void respond(const http::request<http::string_body>& request, http::status status,
               std::string text) {
    http::response<http::string_body> response{status, request.version()};
    finish_text(response, request, std::move(text));
    send(std::move(response));
  }

  template <typename Body>
  void send(http::response<Body>&& response) {
    auto message = std::make_shared<http::response<Body>>(std::move(response));
    response_ = message;
    stream_.expires_after(shared_.config.http_timeout);
    http::async_write(stream_, *message,
                      [self = shared_from_this(), close = message->need_eof()](
                          beast::error_code ec, std::size_t) { self->on_write(close, ec); });
  }

  void on_write(bool close, beast::error_code ec) {
    response_.reset();
    if (ec) return;
    if (linger_) {
      linger();
      return;
    }
    if (close || shared_.stopping) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    do_read();
  }

  beast::tcp_stream stream_;
  Shared& shared_;
  AddressSlot slot_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  // the response being written
  bool linger_ = false;             // the request was refused unread: linger after the answer
  TokenThrottle throttle_;          // wrong tokens on this connection
  asio::steady_timer delay_timer_;  // delays the answer to a wrong token
  std::string peer_ = "?";          // address:port, for the log
  std::uint64_t ticket_ = 0;        // on Shared::awaiting_head while not 0
};

Expected<AccessPolicy> make_policy(const ServerConfig& config) {
  AccessPolicy policy;
  policy.bind_address = config.bind_address;
  for (const auto& host : config.allowed_hosts) {
    auto name = normalize_allowed_host(host);
    if (!name) return Error{name.error().message, "allowed_hosts"};
    policy.allowed_hosts.push_back(std::move(name).value());
  }
  for (const auto& origin : config.allowed_origins) {
    auto normalized = normalize_allowed_origin(origin);
    if (!normalized) return Error{normalized.error().message, "allowed_origins"};
    policy.allowed_origins.push_back(std::move(normalized).value());
  }
  return policy;
}

}  // namespace

// ---------------------------------------------------------------------------------------

struct Server::Impl {
  Impl(Session& session, ServerConfig config)
      : acceptor(asio::make_strand(ioc)), pump_timer(asio::make_strand(ioc)) {
    shared = std::make_unique<Shared>(session, std::move(config), holder_worker, watcher_worker);
  }

  // Declaration order is destruction order reversed: the connections that the io_context
  // and the worker still own when they are destroyed refer to `shared`, so it goes last.
  std::unique_ptr<Shared> shared;
  asio::io_context ioc;
  asio::thread_pool holder_worker{1};
  asio::thread_pool watcher_worker{1};
  tcp::acceptor acceptor;
  asio::steady_timer pump_timer;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::vector<std::thread> threads;
  std::uint16_t port = 0;
  bool started = false;
  bool stopped = false;

  // Pump state, on the timer's strand.
  Clock::time_point next_pump{};
  Clock::time_point last_pulse{};
  std::shared_ptr<TickFrames> tick;
  std::uint64_t event_cursor = 0;

  void do_accept() {
    acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
      on_accept(ec, std::move(s));
    });
  }

  void on_accept(beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || shared->stopping || !acceptor.is_open()) return;
    if (ec) {
      shared->log("accept failed: " + ec.message());
    } else {
      ++shared->counters.connections;
      auto slot = address_slot(socket);
      if (!slot || !make_room()) {
        beast::error_code ignored;
        socket.close(ignored);
      } else {
        beast::error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);
        if (shared->config.socket_send_buffer_bytes > 0) {
          socket.set_option(
              asio::socket_base::send_buffer_size(shared->config.socket_send_buffer_bytes),
              ignored);
        }
        std::make_shared<HttpConnection>(std::move(socket), *shared, std::move(*slot))->run();
      }
    }
    do_accept();
  }

  // True when a TCP slot is free, or was made free by cutting the connection that has
  // waited longest for a request head: so sockets trickling heads cannot keep the operator's
  // next connection out, whose head comes at once (the count goes over the limit until the
  // cut one is gone, by at most the cuts in flight).
  bool make_room() {
    if (shared->open_connections.load() < shared->config.max_connections) return true;
    auto oldest = shared->oldest_awaiting_head();
    if (!oldest) return false;
    oldest->cut();
    return true;
  }

  // The peer's share of the per-address limit: empty for loopback, nothing when used up.
  std::optional<AddressSlot> address_slot(const tcp::socket& socket) {
    beast::error_code ec;
    auto address = socket.remote_endpoint(ec).address();
    if (ec) return std::nullopt;
    if (address.is_v6() && address.to_v6().is_v4_mapped()) {
      address = asio::ip::make_address_v4(asio::ip::v4_mapped, address.to_v6());
    }
    if (address.is_loopback()) return std::optional<AddressSlot>(std::in_place);
    const std::string text = address.to_string();
    if (!shared->take_address(text)) {
      shared->log("refused a connection from " + text + ": " +
                  std::to_string(shared->config.max_connections_per_address) +
                  " connections from this address already");
      return std::nullopt;
    }
    return std::optional<AddressSlot>(std::in_place, *shared, text);
  }

  void schedule_pump() {
    pump_timer.expires_at(next_pump);
    pump_timer.async_wait([this](beast::error_code ec) {
      if (ec || shared->stopping) return;
      pump_once();
      const auto now = Clock::now();
      next_pump += shared->config.pump_period;
      if (next_pump < now) next_pump = now + shared->config.pump_period;
      schedule_pump();
    });
  }

  void pump_once() {
    Pulse pulse;
    bool fresh = false;
    try {
      shared->dispatcher.expire_lease(Clock::now());
      if (auto snapshot = shared->session.latest()) {
        if (!tick || tick->snapshot() != snapshot.get()) {
          tick = std::make_shared<TickFrames>(std::move(snapshot));
          fresh = true;
        }
      }
      const EventBatch batch = shared->session.events_after(event_cursor, 64);
      if (!batch.events.empty()) {
        auto frames = std::make_shared<std::vector<Text>>();
        std::uint64_t missed = batch.missed;
        for (const auto& event : batch.events) {
          frames->push_back(std::make_shared<const std::string>(encode_event_frame(event, missed)));
          missed = 0;
          event_cursor = event.seq;
        }
        pulse.events = std::move(frames);
        fresh = true;
      }
    } catch (const std::exception& e) {
      shared->log(std::string("telemetry pump: session failed: ") + e.what());
      return;
    }
    const auto now = Clock::now();
    if (!fresh && now - last_pulse < kHousekeepingPeriod) return;
    last_pulse = now;
    pulse.tick = tick;
    for (const auto& client : shared->client_list()) client->pulse(pulse);
  }
};

Server::Server(Session& session, ServerConfig config)
    : impl_(std::make_unique<Impl>(session, std::move(config))) {}

Server::~Server() {
  stop();
}

Expected<std::uint16_t> Server::start() {
  Impl& im = *impl_;
  if (im.started) return Error{"the server was started already", "start"};
  const ServerConfig& config = im.shared->config;
  if (auto policy = make_policy(config); policy) {
    im.shared->policy = std::move(policy).value();
  } else {
    return policy.error();
  }
  beast::error_code ec;
  const auto address = asio::ip::make_address(config.bind_address, ec);
  if (ec) return Error{"not a numeric IP address: '" + config.bind_address + "'", "bind"};
  const tcp::endpoint endpoint{address, config.port};
  const auto fail = [&](const char* what) -> Expected<std::uint16_t> {
    beast::error_code ignored;
    im.acceptor.close(ignored);
    return Error{std::string(what) + " " + config.bind_address + ":" + std::to_string(config.port) +
                     ": " + ec.message(),
                 "bind"};
  };
  if (im.acceptor.open(endpoint.protocol(), ec)) return fail("cannot open");
  if (im.acceptor.set_option(asio::socket_base::reuse_address(true), ec)) return fail("cannot set");
  if (im.acceptor.bind(endpoint, ec)) return fail("cannot bind");
  if (im.acceptor.listen(asio::socket_base::max_listen_connections, ec)) {
    return fail("cannot listen on");
  }
  im.port = im.acceptor.local_endpoint(ec).port();
  im.started = true;

  im.work.emplace(im.ioc.get_executor());
  asio::dispatch(im.acceptor.get_executor(), [&im] { im.do_accept(); });
  asio::dispatch(im.pump_timer.get_executor(), [&im] {
    im.next_pump = Clock::now();
    im.schedule_pump();
  });
  const unsigned threads = std::max(1u, config.io_threads);
  for (unsigned i = 0; i < threads; ++i) {
    im.threads.emplace_back([&im] {
      for (;;) {
        try {
          im.ioc.run();
          return;
        } catch (const std::exception& e) {
          // A handler threw: log it and keep serving the other connections.
          im.shared->log(std::string("I/O thread: ") + e.what());
        }
      }
    });
  }
  im.shared->log("listening on " + config.bind_address + ":" + std::to_string(im.port));
  return im.port;
}

void Server::stop() {
  Impl& im = *impl_;
  if (!im.started || im.stopped) return;
  im.stopped = true;
  im.shared->stopping = true;
  asio::post(im.acceptor.get_executor(), [&im] {
    beast::error_code ignored;
    im.acceptor.close(ignored);
  });
  asio::post(im.pump_timer.get_executor(), [&im] { im.pump_timer.cancel(); });

  for (const auto& client : im.shared->client_list()) client->close_gracefully();
  const auto deadline = Clock::now() + im.shared->config.close_timeout;
  while (im.shared->client_count() > 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (const auto& client : im.shared->client_list()) client->abort();
  // Give the aborts a moment to run before the loop stops.
  const auto abort_deadline = Clock::now() + std::chrono::milliseconds(200);
  while (im.shared->client_count() > 0 && Clock::now() < abort_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  im.work.reset();
  im.ioc.stop();
  for (auto& thread : im.threads) thread.join();
  im.threads.clear();
  for (auto* worker : {&im.holder_worker, &im.watcher_worker}) {
    worker->stop();
    worker->join();
  }
  im.shared->log("stopped");
}

std::uint16_t Server::port() const {
  return impl_->port;
}

ServerStats Server::stats() const {
  const Shared& s = *impl_->shared;
  ServerStats out;
  out.connections = s.counters.connections.load();
  out.clients = impl_->shared->client_count();
  out.clients_total = s.counters.clients_total.load();
  out.http_requests = s.counters.http_requests.load();
  out.messages_in = s.counters.messages_in.load();
  out.frames_out = s.counters.frames_out.load();
  out.telemetry_dropped = s.counters.telemetry_dropped.load();
  out.slow_disconnects = s.counters.slow_disconnects.load();
  return out;
}

}  // namespace wheg::net
