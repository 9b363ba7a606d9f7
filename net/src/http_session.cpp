// An HTTP connection's requests (http_session.hpp).

#include "http_session.hpp"

#include <algorithm>
#include <tuple>
#include <utility>

#include <wheg/net/protocol.hpp>
#include <wheg/net/static_files.hpp>

#include "websocket_session.hpp"

namespace wheg::net::detail {
namespace {

constexpr HttpLimits kHttpLimits{};
constexpr std::size_t kReadChunkBytes = 64 * 1024;
// After refusing a request that was not read to its end, what the client still sends is
// read and dropped for this long (or up to this many bytes) before closing.
constexpr auto kLingerTime = std::chrono::seconds(1);
constexpr std::size_t kLingerBytes = std::size_t{1} << 20;

bool offers_subprotocol(const http::request<http::string_body>& request) {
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

std::optional<std::string_view> origin_of(const http::request<http::string_body>& request) {
  const auto it = request.find(http::field::origin);
  if (it == request.end()) return std::nullopt;
  return view(it->value());
}

template <typename Body>
void set_common(http::response<Body>& response, const http::request<http::string_body>& request,
                std::string_view type) {
  response.set(http::field::server, "wheg");
  response.set(http::field::content_type, beast::string_view(type.data(), type.size()));
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
}

void finish_text(http::response<http::string_body>& response,
                 const http::request<http::string_body>& request, std::string text) {
  set_common(response, request, "text/plain; charset=utf-8");
  response.body() = std::move(text);
  response.prepare_payload();
}

}  // namespace

HttpConnection::HttpConnection(tcp::socket&& socket, SharedState& shared, AddressSlot slot)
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

HttpConnection::~HttpConnection() {
  if (ticket_ != 0) shared_.head_arrived(ticket_);
  --shared_.open_connections;
}

void HttpConnection::cut() {
  asio::post(stream_.get_executor(), [self = shared_from_this()] {
    self->ticket_ = 0;  // taken off the list already
    beast::error_code ignored;
    self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    self->stream_.close();
  });
}

void HttpConnection::run() {
  asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
}

void HttpConnection::do_read() {
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(kHttpLimits.header_bytes));
  parser_->body_limit(kHttpLimits.body_bytes);
  stream_.expires_after(shared_.config.header_timeout);
  ticket_ = shared_.await_head(shared_from_this());
  http::async_read(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void HttpConnection::on_read(beast::error_code ec) {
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
HttpOverflow HttpConnection::overflow_of(beast::error_code ec) const {
  if (ec == http::error::body_limit) return HttpOverflow::body;
  if (ec != http::error::header_limit) return HttpOverflow::none;
  const auto data = buffer_.cdata();
  return classify_long_head(std::string_view(static_cast<const char*>(data.data()), data.size()),
                            kHttpLimits);
}

// 414, 431 or 413 with the limit, then the connection ends (the rest of the request is
// not worth reading, and its end cannot be found reliably).
void HttpConnection::refuse_oversized(HttpOverflow overflow) {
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
void HttpConnection::linger() {
  beast::error_code ignored;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  stream_.expires_after(kLingerTime);
  drain(0);
}

void HttpConnection::drain(std::size_t dropped) {
  buffer_.clear();
  stream_.async_read_some(
      buffer_.prepare(kReadChunkBytes),
      [self = shared_from_this(), dropped](beast::error_code ec, std::size_t n) {
        if (!ec && dropped + n < kLingerBytes) self->drain(dropped + n);
      });
}

void HttpConnection::upgrade(http::request<http::string_body>&& request) {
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

void HttpConnection::serve(const http::request<http::string_body>& request) {
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    http::response<http::string_body> response{http::status::method_not_allowed, request.version()};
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
  const StaticLookup lookup = resolve_static_path(shared_.config.web_root, view(request.target()));
  if (refused(request, lookup, "not found\n")) return;
  send_file(request, lookup.file, mime_type(lookup.file.filename().string()), "");
}

// True when the server needs no token or the request presents it. Otherwise the request
// is answered 401: at once without a token, after the throttle's delay with a wrong one
// (closing the connection after the last failure allowed), and false is returned.
bool HttpConnection::authorized(const http::request<http::string_body>& request) {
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

void HttpConnection::refuse_token(unsigned version, bool keep_alive, std::string text) {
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
bool HttpConnection::refused(const http::request<http::string_body>& request,
                             const StaticLookup& lookup, const std::string& not_found_body) {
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
void HttpConnection::serve_data(const http::request<http::string_body>& request) {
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

void HttpConnection::send_file(const http::request<http::string_body>& request,
                               const std::filesystem::path& file, std::string_view type,
                               const std::string& disposition) {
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

void HttpConnection::respond(const http::request<http::string_body>& request, http::status status,
                             std::string text) {
  http::response<http::string_body> response{status, request.version()};
  finish_text(response, request, std::move(text));
  send(std::move(response));
}

template <typename Body>
void HttpConnection::send(http::response<Body>&& response) {
  auto message = std::make_shared<http::response<Body>>(std::move(response));
  response_ = message;
  stream_.expires_after(shared_.config.http_timeout);
  http::async_write(stream_, *message,
                    [self = shared_from_this(), close = message->need_eof()](
                        beast::error_code ec, std::size_t) { self->on_write(close, ec); });
}

void HttpConnection::on_write(bool close, beast::error_code ec) {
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

}  // namespace wheg::net::detail
