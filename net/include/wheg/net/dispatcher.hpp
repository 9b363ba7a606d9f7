#pragma once
// What each op does to the session, and who may do it: control arbitration (one client at a
// time holds control), the checks that need the session's limits and schemas, and the reply
// text. No sockets: the server feeds it parsed messages, tests call it directly.

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <wheg/core/session.hpp>
#include <wheg/net/protocol.hpp>

namespace wheg::net {

// Telemetry a client asked for; owned by its connection.
struct Subscriptions {
  std::array<double, kStreamCount> rate_hz{};  // 0: not subscribed
  bool has(Stream stream) const { return rate_hz[static_cast<std::size_t>(stream)] > 0.0; }
};

class Dispatcher {
 public:
  // `token`: when not empty, taking control needs it. `session` must outlive this.
  // `data_url`: when not empty (the server serves recordings, "/data/"), record replies
  // carry "url": data_url + file.
  // `lease`: control is released when its holder sends nothing for this long.
  Dispatcher(Session& session, std::string token, std::string data_url = {},
             std::chrono::milliseconds lease = std::chrono::seconds(5));

  // Ops that may block until the loop applies them: the server runs these on a worker
  // thread, never on an I/O thread, and calls handle() with subs == nullptr.
  static bool needs_worker(const Request& request);

  // One well-formed request from client `client_id` (any thread; thread-safe). `subs` is the
  // client's subscription state, changed by subscribe and unsubscribe. Returns the reply.
  // Never throws: a throwing session becomes an "internal" error reply.
  std::string handle(std::uint64_t client_id, const Parsed& parsed, Subscriptions* subs,
                     SteadyTime now);

  // The client left. If it held control, control is free again and the robot is stopped.
  void disconnected(std::uint64_t client_id, SteadyTime now);

  // Releases control (stopping the robot, as a hand-over does) when its holder has sent
  // nothing since `now - lease`. The server calls it often; any message renews the lease.
  void expire_lease(SteadyTime now);
  // A message from `client_id` arrived at `now` (handle() calls it too): renews its lease.
  void heard(std::uint64_t client_id, SteadyTime now);

  std::optional<std::uint64_t> control_holder() const;

  // `client_id` presented the token when it connected (the server checks it at the
  // websocket upgrade): its hello needs none to take control.
  void authenticate(std::uint64_t client_id);

 private:
  std::string hello(std::uint64_t client_id, const Parsed& parsed, const HelloOp& op,
                    SteadyTime now);
  std::string drive(const Parsed& parsed, const DriveOp& op, SteadyTime now);
  std::string get(const Parsed& parsed, const GetOp& op);
  std::string execute(std::uint64_t client_id, const Parsed& parsed, Subscriptions* subs,
                      SteadyTime now);
  // Stop the robot and announce who took or released control; called with mutex_ released.
  void hand_over(bool taken, const std::string& who);
  std::string label(std::uint64_t client_id) const;  // with mutex_ held

  Session& session_;
  const std::string token_;
  const std::string data_url_;
  const std::chrono::milliseconds lease_;
  mutable std::mutex mutex_;
  std::optional<std::uint64_t> holder_;
  SteadyTime holder_heard_{};  // the holder's last message
  std::map<std::uint64_t, std::string> names_;
  std::set<std::uint64_t> authenticated_;
  // The command last sent to the session: h and mode carry over to drives that omit them.
  std::optional<DriveCommand> last_command_;
};

}  // namespace wheg::net
