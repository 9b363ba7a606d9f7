#pragma once
// What the listener, the HTTP and websocket sessions and the pump share: the config, the
// dispatcher, the client slots, the slow-request lanes, the counters, the registry of
// websocket clients, the per-address counts and the HTTP connections awaiting a request
// head. Owned by Server::Impl and outliving every connection.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <wheg/net/client_slots.hpp>
#include <wheg/net/dispatcher.hpp>
#include <wheg/net/request_guard.hpp>
#include <wheg/net/server.hpp>
#include <wheg/net/slow_requests.hpp>

namespace boost::asio {
class thread_pool;
}  // namespace boost::asio

namespace wheg::net::detail {

class WsConnection;
class HttpConnection;

struct Counters {
  std::atomic<std::uint64_t> connections{0};
  std::atomic<std::uint64_t> clients_total{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> messages_in{0};
  std::atomic<std::uint64_t> frames_out{0};
  std::atomic<std::uint64_t> telemetry_dropped{0};
  std::atomic<std::uint64_t> slow_disconnects{0};
};

struct SharedState {
  SharedState(Session& s, ServerConfig c, boost::asio::thread_pool& holder,
              boost::asio::thread_pool& watchers);

  Session& session;
  const ServerConfig config;
  Dispatcher dispatcher;
  AccessPolicy policy;  // set by Server::start() before any connection
  SlowRequestGate slow_gate;
  ClientSlots slots;  // websocket slots: the watchers' and the reserve for the holder
  // Slow requests run here, the control holder's apart from everyone else's (finding 9).
  boost::asio::thread_pool& holder_worker;
  boost::asio::thread_pool& watcher_worker;
  Counters counters;
  std::atomic<bool> stopping{false};
  std::atomic<std::size_t> open_connections{0};
  std::atomic<std::uint64_t> next_client_id{1};

  // One more connection from `address` unless it has its limit already.
  bool take_address(const std::string& address);
  void release_address(const std::string& address);

  // HTTP connections waiting for a request head, oldest first (by their ticket): when every
  // TCP slot is taken, the oldest gives its slot to the newcomer.
  std::uint64_t await_head(const std::shared_ptr<HttpConnection>& connection);
  void head_arrived(std::uint64_t ticket);
  // The connection that has waited longest for a request head, taken off the list.
  std::shared_ptr<HttpConnection> oldest_awaiting_head();

  void log(std::string_view text) const;

  // The websocket clients past their handshake.
  void add(std::uint64_t id, const std::shared_ptr<WsConnection>& connection);
  void remove(std::uint64_t id);
  std::shared_ptr<WsConnection> find(std::uint64_t id);
  std::size_t client_count();
  std::vector<std::shared_ptr<WsConnection>> client_list();

 private:
  std::mutex mutex_;
  std::map<std::uint64_t, std::weak_ptr<WsConnection>> clients_;
  std::map<std::string, std::size_t> per_address_;  // open connections by peer address
  std::map<std::uint64_t, std::weak_ptr<HttpConnection>> awaiting_head_;
  std::uint64_t next_ticket_ = 1;  // under mutex_
};

// A non-loopback peer's share of the per-address limit, held by its connection (moved from
// the HTTP connection to the websocket on upgrade); empty for loopback peers.
class AddressSlot {
 public:
  AddressSlot() = default;
  AddressSlot(SharedState& shared, std::string address)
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
  SharedState* shared_ = nullptr;
  std::string address_;
};

}  // namespace wheg::net::detail
