// The state the server's connections share (shared_state.hpp).

#include "shared_state.hpp"

#include <utility>

#include <wheg/net/static_files.hpp>

namespace wheg::net::detail {

SharedState::SharedState(Session& s, ServerConfig c, boost::asio::thread_pool& holder,
                         boost::asio::thread_pool& watchers)
    : session(s),
      config(std::move(c)),
      dispatcher(s, config.token,
                 config.data_root.empty() ? std::string() : std::string(kDataPrefix),
                 config.control_lease),
      slow_gate(SlowRequestLimits{config.max_pending_worker_ops, config.max_pending_per_client}),
      slots(ClientSlotLimits{config.max_clients, config.reserve_clients}),
      holder_worker(holder),
      watcher_worker(watchers) {}

bool SharedState::take_address(const std::string& address) {
  const std::lock_guard lock(mutex_);
  std::size_t& count = per_address_[address];
  if (count >= config.max_connections_per_address) return false;
  ++count;
  return true;
}

void SharedState::release_address(const std::string& address) {
  const std::lock_guard lock(mutex_);
  const auto it = per_address_.find(address);
  if (it != per_address_.end() && --it->second == 0) per_address_.erase(it);
}

std::uint64_t SharedState::await_head(const std::shared_ptr<HttpConnection>& connection) {
  const std::lock_guard lock(mutex_);
  const std::uint64_t ticket = next_ticket_++;
  awaiting_head_[ticket] = connection;
  return ticket;
}

void SharedState::head_arrived(std::uint64_t ticket) {
  const std::lock_guard lock(mutex_);
  awaiting_head_.erase(ticket);
}

std::shared_ptr<HttpConnection> SharedState::oldest_awaiting_head() {
  const std::lock_guard lock(mutex_);
  while (!awaiting_head_.empty()) {
    auto strong = awaiting_head_.begin()->second.lock();
    awaiting_head_.erase(awaiting_head_.begin());
    if (strong) return strong;
  }
  return nullptr;
}

void SharedState::log(std::string_view text) const {
  if (config.log) config.log(text);
}

void SharedState::add(std::uint64_t id, const std::shared_ptr<WsConnection>& connection) {
  const std::lock_guard lock(mutex_);
  clients_[id] = connection;
}

void SharedState::remove(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  clients_.erase(id);
}

std::shared_ptr<WsConnection> SharedState::find(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  const auto it = clients_.find(id);
  return it == clients_.end() ? nullptr : it->second.lock();
}

std::size_t SharedState::client_count() {
  const std::lock_guard lock(mutex_);
  return clients_.size();
}

std::vector<std::shared_ptr<WsConnection>> SharedState::client_list() {
  std::vector<std::shared_ptr<WsConnection>> out;
  const std::lock_guard lock(mutex_);
  out.reserve(clients_.size());
  for (const auto& [id, weak] : clients_) {
    if (auto strong = weak.lock()) out.push_back(std::move(strong));
  }
  return out;
}

}  // namespace wheg::net::detail
