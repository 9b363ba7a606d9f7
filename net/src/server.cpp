// Server's public API (wheg/net/server.hpp), gluing the server's roles together: the
// listener (listener.hpp) admits connections, each an HTTP connection (http_session.hpp)
// that may become a websocket client (websocket_session.hpp); the pump (telemetry_pump.hpp)
// fans the session's snapshots and events out; all of them share shared_state.hpp.
//
// Each connection runs on its own strand. The pump runs on another strand and only posts to
// the connections; two worker threads (the control holder's, everyone else's) run the
// session calls that may block and post the replies back. So a connection's state is only
// ever touched on its strand.

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <wheg/net/request_guard.hpp>
#include <wheg/net/server.hpp>

#include "beast.hpp"
#include "listener.hpp"
#include "shared_state.hpp"
#include "telemetry_pump.hpp"
#include "websocket_session.hpp"

namespace wheg::net {
namespace {

namespace asio = detail::asio;
using detail::Clock;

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

struct Server::Impl {
  Impl(Session& session, ServerConfig config) {
    shared = std::make_unique<detail::SharedState>(session, std::move(config), holder_worker,
                                                   watcher_worker);
    listener.emplace(ioc, *shared);
    pump.emplace(ioc, *shared);
  }

  // Declaration order is destruction order reversed: the connections that the io_context
  // and the worker still own when they are destroyed refer to `shared`, so it goes last.
  std::unique_ptr<detail::SharedState> shared;
  asio::io_context ioc;
  asio::thread_pool holder_worker{1};
  asio::thread_pool watcher_worker{1};
  std::optional<detail::Listener> listener;
  std::optional<detail::TelemetryPump> pump;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::vector<std::thread> threads;
  std::uint16_t port = 0;
  bool started = false;
  bool stopped = false;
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
  auto port = im.listener->open();
  if (!port) return port.error();
  im.port = *port;
  im.started = true;

  im.work.emplace(im.ioc.get_executor());
  im.listener->start();
  im.pump->start();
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
  im.listener->stop();
  im.pump->stop();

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
  const detail::SharedState& s = *impl_->shared;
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
