#pragma once
// An HTTP connection: reads requests under the head timeout and the size limits (answering
// 413 / 414 / 431), checks Host, answers the static files, the recordings under /data/ and
// the token check of /ws, and hands an upgrade to /ws (Origin, token, subprotocol, a client
// slot) to a websocket connection. All of its state is touched on its strand only.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <wheg/net/http_limits.hpp>
#include <wheg/net/static_files.hpp>
#include <wheg/net/token.hpp>

#include "beast.hpp"
#include "shared_state.hpp"

namespace wheg::net::detail {

class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket&& socket, SharedState& shared, AddressSlot slot);
  ~HttpConnection();

  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  // Any thread: every TCP slot is taken and this connection has waited longest for a
  // request head (a trickling socket, or an idle keep-alive): it gives its slot up.
  void cut();

  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec);
  HttpOverflow overflow_of(beast::error_code ec) const;
  void refuse_oversized(HttpOverflow overflow);
  void linger();
  void drain(std::size_t dropped);
  void upgrade(http::request<http::string_body>&& request);
  void serve(const http::request<http::string_body>& request);
  bool authorized(const http::request<http::string_body>& request);
  void refuse_token(unsigned version, bool keep_alive, std::string text);
  bool refused(const http::request<http::string_body>& request, const StaticLookup& lookup,
               const std::string& not_found_body);
  void serve_data(const http::request<http::string_body>& request);
  void send_file(const http::request<http::string_body>& request, const std::filesystem::path& file,
                 std::string_view type, const std::string& disposition);
  void respond(const http::request<http::string_body>& request, http::status status,
               std::string text);
  template <typename Body>
  void send(http::response<Body>&& response);
  void on_write(bool close, beast::error_code ec);

  beast::tcp_stream stream_;
  SharedState& shared_;
  AddressSlot slot_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  // the response being written
  bool linger_ = false;             // the request was refused unread: linger after the answer
  TokenThrottle throttle_;          // wrong tokens on this connection
  asio::steady_timer delay_timer_;  // delays the answer to a wrong token
  std::string peer_ = "?";          // address:port, for the log
  std::uint64_t ticket_ = 0;        // on SharedState's awaiting-head list while not 0
};

}  // namespace wheg::net::detail
