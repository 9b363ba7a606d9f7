#pragma once
// HTTP static files and the wheg.v1 websocket API on one port, in front of a Session.
// Boost.Beast stays inside net/src (server.cpp and the roles it glues together: listener,
// HTTP and websocket sessions, pump): including this header costs nothing.
//
// Threads: `io_threads` run all sockets (one strand per connection); two worker threads run
// the session calls that may block (scene, controller, sim, spawn, remove, record, get of
// anything but status), one for the control holder's and one for everyone else's, so that
// watchers never delay the operator; a timer fans the session's snapshots and events out to
// subscribers.
// Nothing here runs on, or waits for, the session's loop thread.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/session.hpp>

namespace wheg::net {

struct ServerConfig {
  std::string bind_address = "127.0.0.1";  // numeric IPv4 or IPv6 address
  std::uint16_t port = 8080;               // 0: any free port, see Server::start()
  std::filesystem::path web_root;          // static files; empty: every file is a 404
  // Recordings (the session's data folder): GET /data/<file>.csv downloads one, /data/ lists
  // them, and record replies carry the download "url". Empty: /data/ is a 404.
  std::filesystem::path data_root;
  // Not empty: every websocket upgrade, GET /ws and /data request must present it
  // (`?token=` or `Authorization: Bearer`, token.hpp), else 401. The static page is free.
  // Wrong tokens are answered after a delay doubling from token_failure_delay, and the
  // connection is closed at the max_token_failures-th.
  std::string token;
  unsigned max_token_failures = 3;
  std::chrono::milliseconds token_failure_delay{250};
  // Besides localhost, loopback addresses and bind_address, the Host names served (others get
  // 403), and besides the server's own origin, the origins whose pages may open a websocket.
  // Normalized by normalize_allowed_host / normalize_allowed_origin (request_guard.hpp).
  std::vector<std::string> allowed_hosts;
  std::vector<std::string> allowed_origins;
  // Control is released when its holder sends nothing for this long.
  std::chrono::milliseconds control_lease{5000};
  unsigned io_threads = 2;

  std::size_t max_clients = 64;  // websocket clients; more get HTTP 503
  // Websocket slots beyond max_clients kept for the client that takes control, so that
  // watchers filling max_clients cannot lock the operator out. A client admitted into one
  // must hold control within reserve_grace or is closed (1008); once it holds control it
  // takes the oldest watcher's slot (that watcher is closed, 1013), freeing the reserve.
  std::size_t reserve_clients = 2;
  std::chrono::milliseconds reserve_grace{3000};
  // Every TCP connection. Beyond, the one that has waited longest for a request head is cut
  // for the newcomer (trickling sockets cannot keep the operator's page out); when none
  // waits for a head, the newcomer is closed at once.
  std::size_t max_connections = 256;
  // TCP connections (websockets included) from one non-loopback address; more are closed at
  // once. Loopback is exempt: every local user and the operator's own browser share it.
  std::size_t max_connections_per_address = 32;
  // Per client send queue. Telemetry frames never pile up (a newer frame of a stream
  // replaces one still waiting); replies and events do, up to these limits, and then the
  // client is disconnected.
  std::size_t max_queue_frames = 512;
  std::size_t max_queue_bytes = std::size_t{8} << 20;
  // A client whose socket takes no data for this long is disconnected.
  std::chrono::milliseconds write_stall_timeout{3000};
  std::chrono::milliseconds pump_period{5};  // telemetry fan-out check
  // A request head (and its small body) must arrive within header_timeout of the connection
  // or the previous answer, so trickling sockets do not hold slots; an answer must be
  // written within http_timeout.
  std::chrono::milliseconds header_timeout{5000};
  std::chrono::milliseconds http_timeout{30000};
  std::chrono::milliseconds handshake_timeout{10000};
  std::chrono::milliseconds close_timeout{1000};  // stop(): time given to close handshakes
  // Slow requests (run on a worker) waiting or running: per lane (the control holder's, the
  // watchers'), and per watcher; more get a "busy" error.
  std::size_t max_pending_worker_ops = 64;
  std::size_t max_pending_per_client = 16;
  int socket_send_buffer_bytes = 0;  // 0: the system's default (tests shrink it)

  // Called from I/O threads for notable happenings (bind, disconnects); may be empty.
  std::function<void(std::string_view)> log;
};

struct ServerStats {
  std::uint64_t connections = 0;    // TCP connections accepted
  std::uint64_t clients = 0;        // websocket clients now
  std::uint64_t clients_total = 0;  // websocket clients ever
  std::uint64_t http_requests = 0;
  std::uint64_t messages_in = 0;        // websocket messages read
  std::uint64_t frames_out = 0;         // websocket messages written
  std::uint64_t telemetry_dropped = 0;  // replaced before they were sent
  std::uint64_t slow_disconnects = 0;   // clients dropped for not reading
};

class Server {
 public:
  // `session` must outlive the server (stop() before destroying the session).
  Server(Session& session, ServerConfig config);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the threads. Returns the bound port (useful with port 0), or
  // an error naming "bind" when the address is bad or taken. Call once.
  Expected<std::uint16_t> start();

  // Sends every client a close frame (going away), waits up to close_timeout for the
  // handshakes, then stops and joins the threads. Idempotent; safe without start().
  void stop();

  std::uint16_t port() const;
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wheg::net
