#pragma once
// Boost.Asio and Beast for the socket side of the server (the server, the listener, the
// sessions, the pump), with the short names those files use for them.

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

#include <chrono>
#include <string_view>

namespace wheg::net::detail {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

inline std::string_view view(beast::string_view text) {
  return {text.data(), text.size()};
}

}  // namespace wheg::net::detail
