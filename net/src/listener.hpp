#pragma once
// The accept loop and connection admission: the per-address limit (loopback exempt), the
// TCP slot cap, and, when every slot is taken, the eviction of the connection that has
// waited longest for a request head (so trickling sockets cannot keep the operator out).
// Each admitted socket becomes an HTTP connection on a strand of its own.

#include <cstdint>
#include <optional>

#include <wheg/net/server.hpp>

#include "beast.hpp"
#include "shared_state.hpp"

namespace wheg::net::detail {

class Listener {
 public:
  Listener(asio::io_context& ioc, SharedState& shared);

  // Opens, binds and listens on the configured address and port; the port bound.
  Expected<std::uint16_t> open();
  // Starts accepting (on the acceptor's strand).
  void start();
  // Any thread: stops accepting.
  void stop();

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);
  bool make_room();
  std::optional<AddressSlot> address_slot(const tcp::socket& socket);

  asio::io_context& ioc_;
  SharedState& shared_;
  tcp::acceptor acceptor_;
};

}  // namespace wheg::net::detail
