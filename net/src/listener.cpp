// The accept loop and connection admission (listener.hpp).

#include "listener.hpp"

#include <memory>
#include <string>
#include <utility>

#include "http_session.hpp"

namespace wheg::net::detail {

Listener::Listener(asio::io_context& ioc, SharedState& shared)
    : ioc_(ioc), shared_(shared), acceptor_(asio::make_strand(ioc)) {}

Expected<std::uint16_t> Listener::open() {
  const ServerConfig& config = shared_.config;
  beast::error_code ec;
  const auto address = asio::ip::make_address(config.bind_address, ec);
  if (ec) return Error{"not a numeric IP address: '" + config.bind_address + "'", "bind"};
  const tcp::endpoint endpoint{address, config.port};
  const auto fail = [&](const char* what) -> Expected<std::uint16_t> {
    beast::error_code ignored;
    acceptor_.close(ignored);
    return Error{std::string(what) + " " + config.bind_address + ":" + std::to_string(config.port) +
                     ": " + ec.message(),
                 "bind"};
  };
  if (acceptor_.open(endpoint.protocol(), ec)) return fail("cannot open");
  if (acceptor_.set_option(asio::socket_base::reuse_address(true), ec)) return fail("cannot set");
  if (acceptor_.bind(endpoint, ec)) return fail("cannot bind");
  if (acceptor_.listen(asio::socket_base::max_listen_connections, ec)) {
    return fail("cannot listen on");
  }
  return acceptor_.local_endpoint(ec).port();
}

void Listener::start() {
  asio::dispatch(acceptor_.get_executor(), [this] { do_accept(); });
}

void Listener::stop() {
  asio::post(acceptor_.get_executor(), [this] {
    beast::error_code ignored;
    acceptor_.close(ignored);
  });
}

void Listener::do_accept() {
  acceptor_.async_accept(asio::make_strand(ioc_), [this](beast::error_code ec, tcp::socket s) {
    on_accept(ec, std::move(s));
  });
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == asio::error::operation_aborted || shared_.stopping || !acceptor_.is_open()) return;
  if (ec) {
    shared_.log("accept failed: " + ec.message());
  } else {
    ++shared_.counters.connections;
    auto slot = address_slot(socket);
    if (!slot || !make_room()) {
      beast::error_code ignored;
      socket.close(ignored);
    } else {
      beast::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      if (shared_.config.socket_send_buffer_bytes > 0) {
        socket.set_option(
            asio::socket_base::send_buffer_size(shared_.config.socket_send_buffer_bytes), ignored);
      }
      std::make_shared<HttpConnection>(std::move(socket), shared_, std::move(*slot))->run();
    }
  }
  do_accept();
}

// True when a TCP slot is free, or was made free by cutting the connection that has
// waited longest for a request head: so sockets trickling heads cannot keep the operator's
// next connection out, whose head comes at once (the count goes over the limit until the
// cut one is gone, by at most the cuts in flight).
bool Listener::make_room() {
  if (shared_.open_connections.load() < shared_.config.max_connections) return true;
  auto oldest = shared_.oldest_awaiting_head();
  if (!oldest) return false;
  oldest->cut();
  return true;
}

// The peer's share of the per-address limit: empty for loopback, nothing when used up.
std::optional<AddressSlot> Listener::address_slot(const tcp::socket& socket) {
  beast::error_code ec;
  auto address = socket.remote_endpoint(ec).address();
  if (ec) return std::nullopt;
  if (address.is_v6() && address.to_v6().is_v4_mapped()) {
    address = asio::ip::make_address_v4(asio::ip::v4_mapped, address.to_v6());
  }
  if (address.is_loopback()) return std::optional<AddressSlot>(std::in_place);
  const std::string text = address.to_string();
  if (!shared_.take_address(text)) {
    shared_.log("refused a connection from " + text + ": " +
                std::to_string(shared_.config.max_connections_per_address) +
                " connections from this address already");
    return std::nullopt;
  }
  return std::optional<AddressSlot>(std::in_place, shared_, text);
}

}  // namespace wheg::net::detail
