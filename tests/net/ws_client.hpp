#pragma once
// A real Beast websocket client (and a one-shot HTTP client) for the integration tests and
// benchmarks, always to 127.0.0.1. Beast stays inside ws_client.cpp.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace wheg::net::testing {

using namespace std::chrono_literals;
using Json = nlohmann::json;

using Headers = std::vector<std::pair<std::string, std::string>>;

struct ConnectOptions {
  std::string subprotocol = "wheg.v1";  // empty: offer none
  std::string target = "/ws";
  int receive_buffer_bytes = 0;  // 0: the system's default
  std::string host;              // the Host header; empty: 127.0.0.1:<port>
  Headers headers;               // more request headers (Origin, ...)
};

struct HandshakeResult {
  bool ok = false;
  int http_status = 0;  // of the upgrade response
  std::string error;
};

struct Received {
  Json message;
  std::chrono::steady_clock::time_point at;
};

class WsClient {
 public:
  // nullptr when the connection or the handshake fails (details in *result).
  static std::unique_ptr<WsClient> connect(std::uint16_t port, const ConnectOptions& options = {},
                                           HandshakeResult* result = nullptr);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  void send_text(std::string text);
  void send_json(const Json& message) { send_text(message.dump()); }
  void send_binary(std::string data);

  // Sends `message` (with a fresh "id" unless it has one) and waits for the reply with that
  // id; a null Json on timeout. Other messages stay queued.
  Json request(Json message, std::chrono::milliseconds timeout = 3s);

  // Removes and returns the first queued message for which `match` holds, waiting for it.
  std::optional<Received> wait_for(const std::function<bool(const Json&)>& match,
                                   std::chrono::milliseconds timeout);
  // Removes and returns everything queued.
  std::vector<Received> take_all();
  std::size_t received_total() const;

  void pause_reading();
  void resume_reading();

  // Normal close handshake; returns when the connection ended or after the timeout.
  void close(std::chrono::milliseconds timeout = 2s);
  // Drops the TCP connection without a close handshake.
  void abort();
  bool wait_closed(std::chrono::milliseconds timeout);
  bool closed() const;
  int close_code() const;  // websocket close code sent by the server, 0 when none

 private:
  struct Impl;
  explicit WsClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct HttpResult {
  int status = 0;
  std::string content_type;
  std::string content_disposition;
  std::string body;
  std::uint64_t content_length = 0;
  bool ok = false;  // the exchange completed
};

// One request on a fresh connection; the target is sent exactly as given.
// Host is 127.0.0.1 unless `headers` names another.
HttpResult http_request(std::uint16_t port, const std::string& method, const std::string& target,
                        const std::string& body = {}, const Headers& headers = {});

// A websocket upgrade of /ws offering wheg.v1, with `headers` (Host: 127.0.0.1:<port> unless
// given); the answer with its body when it is not 101. The connection is closed after.
HttpResult upgrade_request(std::uint16_t port, const Headers& headers);

// Status of a websocket upgrade request (101 when accepted) offering `subprotocol` (none
// when empty); the connection is closed right after.
int upgrade_status(std::uint16_t port, const std::string& target, const std::string& subprotocol);

// GETs of `targets` one after another on one kept-alive connection, each with `headers`;
// one answer per request that was answered (fewer when the server closed the connection),
// each with the time from sending to the full answer.
struct TimedResult {
  HttpResult result;
  std::chrono::milliseconds took{0};
};
std::vector<TimedResult> keep_alive_gets(std::uint16_t port,
                                         const std::vector<std::string>& targets,
                                         const Headers& headers = {});

}  // namespace wheg::net::testing
