#include "ws_client.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#pragma GCC diagnostic pop

namespace wheg::net::testing {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

tcp::endpoint loopback(std::uint16_t port) {
  return {asio::ip::make_address("127.0.0.1"), port};
}

}  // namespace

struct WsClient::Impl {
  asio::io_context ioc;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  websocket::stream<tcp::socket> ws{ioc};
  std::thread thread;
  beast::flat_buffer buffer;

  std::deque<std::string> outbox;  // on the io thread
  std::deque<bool> outbox_binary;
  bool writing = false;
  bool reading = false;
  std::atomic<bool> paused{false};

  mutable std::mutex mutex;
  std::condition_variable changed;
  std::deque<Received> inbox;
  std::size_t total = 0;
  bool is_closed = false;
  int code = 0;
  std::uint64_t next_id = 1;

  void start_read() {
    if (reading || paused) return;
    reading = true;
    ws.async_read(buffer, [this](beast::error_code ec, std::size_t) { on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    reading = false;
    if (ec) {
      const std::lock_guard lock(mutex);
      is_closed = true;
      code = static_cast<int>(ws.reason().code);
      changed.notify_all();
      return;
    }
    Json message;
    try {
      message = Json::parse(beast::buffers_to_string(buffer.data()));
    } catch (const std::exception&) {
      message = Json{{"unparsable", beast::buffers_to_string(buffer.data())}};
    }
    buffer.consume(buffer.size());
    {
      const std::lock_guard lock(mutex);
      inbox.push_back(Received{std::move(message), std::chrono::steady_clock::now()});
      ++total;
    }
    changed.notify_all();
    start_read();
  }

  void queue(std::string data, bool binary) {
    asio::post(ioc, [this, data = std::move(data), binary]() mutable {
      outbox.push_back(std::move(data));
      outbox_binary.push_back(binary);
      if (!writing) write_next();
    });
  }

  void write_next() {
    if (outbox.empty()) return;
    writing = true;
    ws.binary(outbox_binary.front());
    ws.async_write(asio::buffer(outbox.front()), [this](beast::error_code ec, std::size_t) {
      writing = false;
      outbox.pop_front();
      outbox_binary.pop_front();
      if (!ec) write_next();
    });
  }

  void stop_thread() {
    asio::post(ioc, [this] {
      beast::error_code ignored;
      beast::get_lowest_layer(ws).close(ignored);
    });
    work.reset();
    if (thread.joinable()) thread.join();
  }
};

WsClient::WsClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<WsClient> WsClient::connect(std::uint16_t port, const ConnectOptions& options,
                                            HandshakeResult* result) {
  HandshakeResult local;
  HandshakeResult& out = result ? *result : local;
  auto impl = std::make_unique<Impl>();
  beast::error_code ec;
  auto& socket = beast::get_lowest_layer(impl->ws);
  socket.open(tcp::v4(), ec);
  if (!ec && options.receive_buffer_bytes > 0) {
    socket.set_option(asio::socket_base::receive_buffer_size(options.receive_buffer_bytes), ec);
  }
  if (!ec) socket.connect(loopback(port), ec);
  if (ec) {
    out.error = "connect: " + ec.message();
    return nullptr;
  }
  const std::string subprotocol = options.subprotocol;
  const Headers headers = options.headers;
  impl->ws.set_option(
      websocket::stream_base::decorator([subprotocol, headers](websocket::request_type& r) {
        if (!subprotocol.empty()) r.set(http::field::sec_websocket_protocol, subprotocol);
        for (const auto& [name, value] : headers) r.set(name, value);
      }));
  websocket::response_type response;
  const std::string host =
      options.host.empty() ? "127.0.0.1:" + std::to_string(port) : options.host;
  impl->ws.handshake(response, host, options.target, ec);
  out.http_status = static_cast<int>(response.result_int());
  if (ec) {
    out.error = "handshake: " + ec.message();
    return nullptr;
  }
  out.ok = true;
  impl->ws.read_message_max(64u << 20);
  impl->work.emplace(impl->ioc.get_executor());
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->ioc.run(); });
  asio::post(impl->ioc, [raw] { raw->start_read(); });
  return std::unique_ptr<WsClient>(new WsClient(std::move(impl)));
}

WsClient::~WsClient() {
  if (!closed()) close(500ms);
  impl_->stop_thread();
}

void WsClient::send_text(std::string text) {
  impl_->queue(std::move(text), false);
}
void WsClient::send_binary(std::string data) {
  impl_->queue(std::move(data), true);
}

Json WsClient::request(Json message, std::chrono::milliseconds timeout) {
  if (!message.contains("id")) {
    const std::lock_guard lock(impl_->mutex);
    message["id"] = impl_->next_id++;
  }
  const Json id = message["id"];
  send_json(message);
  const auto reply = wait_for(
      [&](const Json& m) {
        return m.value("op", "") == "reply" && m.contains("id") && m["id"] == id;
      },
      timeout);
  return reply ? reply->message : Json();
}

std::optional<Received> WsClient::wait_for(const std::function<bool(const Json&)>& match,
                                           std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  std::optional<Received> found;
  impl_->changed.wait_for(lock, timeout, [&] {
    for (auto it = impl_->inbox.begin(); it != impl_->inbox.end(); ++it) {
      if (match(it->message)) {
        found = std::move(*it);
        impl_->inbox.erase(it);
        return true;
      }
    }
    return false;
  });
  return found;
}

std::vector<Received> WsClient::take_all() {
  const std::lock_guard lock(impl_->mutex);
  std::vector<Received> out(std::make_move_iterator(impl_->inbox.begin()),
                            std::make_move_iterator(impl_->inbox.end()));
  impl_->inbox.clear();
  return out;
}

std::size_t WsClient::received_total() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->total;
}

void WsClient::pause_reading() {
  impl_->paused = true;
}

void WsClient::resume_reading() {
  impl_->paused = false;
  Impl* raw = impl_.get();
  asio::post(impl_->ioc, [raw] { raw->start_read(); });
}

void WsClient::close(std::chrono::milliseconds timeout) {
  Impl* raw = impl_.get();
  asio::post(impl_->ioc, [raw] {
    raw->ws.async_close(websocket::close_code::normal, [raw](beast::error_code) {
      const std::lock_guard lock(raw->mutex);
      raw->is_closed = true;
      raw->changed.notify_all();
    });
  });
  wait_closed(timeout);
}

void WsClient::abort() {
  Impl* raw = impl_.get();
  asio::post(impl_->ioc, [raw] {
    beast::error_code ignored;
    beast::get_lowest_layer(raw->ws).close(ignored);
  });
  wait_closed(1s);
}

bool WsClient::wait_closed(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  return impl_->changed.wait_for(lock, timeout, [&] { return impl_->is_closed; });
}

bool WsClient::closed() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->is_closed;
}

int WsClient::close_code() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->code;
}

HttpResult http_request(std::uint16_t port, const std::string& method, const std::string& target,
                        const std::string& body, const Headers& headers) {
  HttpResult out;
  asio::io_context ioc;
  tcp::socket socket(ioc);
  beast::error_code ec;
  socket.connect(loopback(port), ec);
  if (ec) return out;
  http::request<http::string_body> request;
  request.method_string(method);
  request.target(target);
  request.version(11);
  request.set(http::field::host, "127.0.0.1");
  request.set(http::field::connection, "close");
  for (const auto& [name, value] : headers) request.set(name, value);
  request.body() = body;
  request.prepare_payload();
  http::write(socket, request, ec);
  if (ec) return out;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.skip(method == "HEAD");
  http::read(socket, buffer, parser, ec);
  if (ec && ec != http::error::end_of_stream) return out;
  const auto& response = parser.get();
  out.status = static_cast<int>(response.result_int());
  out.content_type = std::string(response[http::field::content_type]);
  out.content_disposition = std::string(response[http::field::content_disposition]);
  out.body = response.body();
  if (response.has_content_length()) {
    out.content_length = std::stoull(std::string(response[http::field::content_length]));
  }
  out.ok = true;
  return out;
}

int upgrade_status(std::uint16_t port, const std::string& target, const std::string& subprotocol) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  beast::error_code ec;
  socket.connect(loopback(port), ec);
  if (ec) return 0;
  http::request<http::empty_body> request{http::verb::get, target, 11};
  request.set(http::field::host, "127.0.0.1");
  request.set(http::field::upgrade, "websocket");
  request.set(http::field::connection, "Upgrade");
  request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  request.set(http::field::sec_websocket_version, "13");
  if (!subprotocol.empty()) request.set(http::field::sec_websocket_protocol, subprotocol);
  http::write(socket, request, ec);
  if (ec) return 0;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.skip(false);
  http::read_header(socket, buffer, parser, ec);
  if (ec) return 0;
  return static_cast<int>(parser.get().result_int());
}

HttpResult upgrade_request(std::uint16_t port, const Headers& headers) {
  HttpResult out;
  asio::io_context ioc;
  tcp::socket socket(ioc);
  beast::error_code ec;
  socket.connect(loopback(port), ec);
  if (ec) return out;
  http::request<http::empty_body> request{http::verb::get, "/ws", 11};
  request.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  request.set(http::field::upgrade, "websocket");
  request.set(http::field::connection, "Upgrade");
  request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  request.set(http::field::sec_websocket_version, "13");
  request.set(http::field::sec_websocket_protocol, "wheg.v1");
  for (const auto& [name, value] : headers) request.set(name, value);
  http::write(socket, request, ec);
  if (ec) return out;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  http::read_header(socket, buffer, parser, ec);
  if (ec) return out;
  out.status = static_cast<int>(parser.get().result_int());
  if (out.status != 101) {
    http::read(socket, buffer, parser, ec);
    if (ec && ec != http::error::end_of_stream) return out;
    out.body = parser.get().body();
  }
  out.ok = true;
  return out;
}

std::vector<TimedResult> keep_alive_gets(std::uint16_t port,
                                         const std::vector<std::string>& targets,
                                         const Headers& headers) {
  std::vector<TimedResult> out;
  asio::io_context ioc;
  tcp::socket socket(ioc);
  beast::error_code ec;
  socket.connect(loopback(port), ec);
  if (ec) return out;
  beast::flat_buffer buffer;
  for (const auto& target : targets) {
    http::request<http::empty_body> request{http::verb::get, target, 11};
    request.set(http::field::host, "127.0.0.1:" + std::to_string(port));
    request.keep_alive(true);
    for (const auto& [name, value] : headers) request.set(name, value);
    const auto start = std::chrono::steady_clock::now();
    http::write(socket, request, ec);
    if (ec) return out;
    http::response_parser<http::string_body> parser;
    http::read(socket, buffer, parser, ec);
    if (ec) return out;
    TimedResult answer;
    answer.took = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - start);
    answer.result.status = static_cast<int>(parser.get().result_int());
    answer.result.body = parser.get().body();
    answer.result.ok = true;
    out.push_back(std::move(answer));
  }
  return out;
}

}  // namespace wheg::net::testing
