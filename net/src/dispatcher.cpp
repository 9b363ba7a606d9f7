#include <algorithm>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include <wheg/net/dispatcher.hpp>
#include <wheg/net/token.hpp>

#include "json_writer.hpp"

namespace wheg::net {
namespace {

using detail::JsonWriter;

constexpr std::string_view kOps[] = {"hello",  "subscribe",  "unsubscribe", "drive",
                                     "sim",    "controller", "scene",       "spawn",
                                     "remove", "get",        "record"};

std::string error_reply(const Parsed& parsed, ErrorCode code, std::string message,
                        std::string field = {}) {
  return encode_error(parsed.id, parsed.op,
                      ProtocolError{code, std::move(message), std::move(field)});
}

std::string session_error(const Parsed& parsed, const Error& error) {
  return error_reply(parsed, ErrorCode::rejected, error.message, error.field);
}

// Scenes and obstacles exist only where the world is simulated.
std::string no_simulation(const Parsed& parsed) {
  return error_reply(parsed, ErrorCode::rejected,
                     "not available here: the real robot has no scenes or obstacles", "op");
}

std::string subscriptions_result(const Subscriptions& subs) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("subscribed").begin_object();
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    if (subs.rate_hz[i] > 0.0) w.key(to_string(static_cast<Stream>(i))).exact(subs.rate_hz[i]);
  }
  w.end_object();
  w.end_object();
  return out;
}

bool requires_control(const Request& request) {
  return !std::holds_alternative<HelloOp>(request) &&
         !std::holds_alternative<SubscribeOp>(request) &&
         !std::holds_alternative<UnsubscribeOp>(request) && !std::holds_alternative<GetOp>(request);
}

}  // namespace

Dispatcher::Dispatcher(Session& session, std::string token, std::string data_url,
                       std::chrono::milliseconds lease)
    : session_(session), token_(std::move(token)), data_url_(std::move(data_url)), lease_(lease) {}

bool Dispatcher::needs_worker(const Request& request) {
  if (const auto* get = std::get_if<GetOp>(&request)) return get->what != GetWhat::status;
  return std::holds_alternative<SimOp>(request) || std::holds_alternative<ControllerOp>(request) ||
         std::holds_alternative<SceneOp>(request) || std::holds_alternative<SpawnOp>(request) ||
         std::holds_alternative<RemoveOp>(request) || std::holds_alternative<RecordOp>(request);
}

std::optional<std::uint64_t> Dispatcher::control_holder() const {
  const std::lock_guard lock(mutex_);
  return holder_;
}

void Dispatcher::authenticate(std::uint64_t client_id) {
  const std::lock_guard lock(mutex_);
  authenticated_.insert(client_id);
}

std::string Dispatcher::label(std::uint64_t client_id) const {
  std::string text = "client " + std::to_string(client_id);
  if (const auto it = names_.find(client_id); it != names_.end() && !it->second.empty()) {
    text += " (" + it->second + ")";
  }
  return text;
}

void Dispatcher::hand_over(bool taken, const std::string& who) {
  // The one place a change of operator stops the robot: the one leaving does not wait for
  // the deadman, the one arriving starts from rest.
  session_.stop_motion();
  session_.publish_event(EventKind::control, taken ? "control_taken" : "control_released", "net",
                         who + (taken ? " took control" : " released control"));
}

void Dispatcher::heard(std::uint64_t client_id, SteadyTime now) {
  const std::lock_guard lock(mutex_);
  if (holder_ == client_id) holder_heard_ = std::max(holder_heard_, now);
}

void Dispatcher::expire_lease(SteadyTime now) {
  std::string who;
  {
    const std::lock_guard lock(mutex_);
    if (!holder_ || now - holder_heard_ < lease_) return;
    who = label(*holder_);
    holder_.reset();
    last_command_.reset();
  }
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(lease_).count();
  hand_over(false, who + " sent nothing for " + std::to_string(ms) + " ms (the lease);");
}

void Dispatcher::disconnected(std::uint64_t client_id, SteadyTime /*now*/) {
  std::string who;
  bool released = false;
  {
    const std::lock_guard lock(mutex_);
    who = label(client_id);
    names_.erase(client_id);
    authenticated_.erase(client_id);
    if (holder_ == client_id) {
      holder_.reset();
      last_command_.reset();
      released = true;
    }
  }
  if (released) {
    try {
      hand_over(false, who + " left;");
    } catch (const std::exception&) {
      // The session is failing already; nothing more to do for a leaving client.
    }
  }
}

std::string Dispatcher::handle(std::uint64_t client_id, const Parsed& parsed, Subscriptions* subs,
                               SteadyTime now) {
  heard(client_id, now);
  if (!parsed.request) return encode_error(parsed.id, parsed.op, parsed.error);
  try {
    return execute(client_id, parsed, subs, now);
  } catch (const std::exception& e) {
    return error_reply(parsed, ErrorCode::internal, std::string("session failed: ") + e.what());
  }
}

std::string Dispatcher::execute(std::uint64_t client_id, const Parsed& parsed, Subscriptions* subs,
                                SteadyTime now) {
  const Request& request = *parsed.request;
  if (const auto* op = std::get_if<HelloOp>(&request)) return hello(client_id, parsed, *op, now);
  if (requires_control(request)) {
    const std::lock_guard lock(mutex_);
    if (holder_ != client_id) {
      return error_reply(
          parsed, ErrorCode::not_in_control,
          holder_ ? label(*holder_) + " holds control" : "send hello with \"control\": true first",
          "op");
    }
  }

  return std::visit(
      [&](const auto& op) -> std::string {
        using T = std::decay_t<decltype(op)>;
        if constexpr (std::is_same_v<T, HelloOp>) {
          return hello(client_id, parsed, op, now);
        } else if constexpr (std::is_same_v<T, SubscribeOp>) {
          if (!subs) return error_reply(parsed, ErrorCode::internal, "no subscription state");
          const double rate = op.rate_hz.value_or(kDefaultRateHz);
          for (const Stream s : op.streams) subs->rate_hz[static_cast<std::size_t>(s)] = rate;
          return encode_ok(parsed.id, parsed.op, subscriptions_result(*subs));
        } else if constexpr (std::is_same_v<T, UnsubscribeOp>) {
          if (!subs) return error_reply(parsed, ErrorCode::internal, "no subscription state");
          if (op.streams.empty()) subs->rate_hz.fill(0.0);
          for (const Stream s : op.streams) subs->rate_hz[static_cast<std::size_t>(s)] = 0.0;
          return encode_ok(parsed.id, parsed.op, subscriptions_result(*subs));
        } else if constexpr (std::is_same_v<T, DriveOp>) {
          return drive(parsed, op, now);
        } else if constexpr (std::is_same_v<T, SimOp>) {
          const auto status = session_.sim(op.action);
          if (!status) return session_error(parsed, status.error());
          return encode_ok(parsed.id, parsed.op, encode_status(*status));
        } else if constexpr (std::is_same_v<T, ControllerOp>) {
          if (auto error = check_controller_change(op.change, session_.controllers())) {
            return encode_error(parsed.id, parsed.op, *error);
          }
          const auto list = session_.change_controller(op.change);
          if (!list) return session_error(parsed, list.error());
          return encode_ok(parsed.id, parsed.op, encode_controllers(*list));
        } else if constexpr (std::is_same_v<T, SceneOp>) {
          SimulationControl* sim = session_.simulation();
          if (sim == nullptr) return no_simulation(parsed);
          if (const auto status = sim->load_scene(op.source); !status) {
            return session_error(parsed, status.error());
          }
          return encode_ok(parsed.id, parsed.op, encode_status(session_.status()));
        } else if constexpr (std::is_same_v<T, SpawnOp>) {
          SimulationControl* sim = session_.simulation();
          if (sim == nullptr) return no_simulation(parsed);
          const auto id = sim->spawn(op.spec);
          if (!id) return session_error(parsed, id.error());
          std::string out;
          JsonWriter(out).begin_object().key("obstacle").string(*id).end_object();
          return encode_ok(parsed.id, parsed.op, out);
        } else if constexpr (std::is_same_v<T, RemoveOp>) {
          SimulationControl* sim = session_.simulation();
          if (sim == nullptr) return no_simulation(parsed);
          if (const auto status = sim->remove(op.id); !status) {
            return session_error(parsed, status.error());
          }
          std::string out;
          JsonWriter(out).begin_object().key("obstacle").string(op.id).end_object();
          return encode_ok(parsed.id, parsed.op, out);
        } else if constexpr (std::is_same_v<T, GetOp>) {
          return get(parsed, op);
        } else if constexpr (std::is_same_v<T, RecordOp>) {
          const auto info = session_.record(op.request);
          if (!info) return session_error(parsed, info.error());
          return encode_ok(parsed.id, parsed.op, encode_record(*info, data_url_));
        }
      },
      request);
}

std::string Dispatcher::hello(std::uint64_t client_id, const Parsed& parsed, const HelloOp& op,
                              SteadyTime now) {
  bool took = false;
  bool released = false;
  std::string who;
  std::optional<std::uint64_t> holder;
  {
    const std::lock_guard lock(mutex_);
    if (!op.name.empty() || !names_.contains(client_id)) names_[client_id] = op.name;
    who = label(client_id);
    if (op.control && holder_ != client_id) {
      if (!token_.empty() && !authenticated_.contains(client_id) &&
          !same_token(op.token.value_or(""), token_)) {
        return error_reply(parsed, ErrorCode::unauthorized,
                           op.token ? "wrong token" : "this server needs a token for control",
                           "token");
      }
      if (holder_) {
        return error_reply(parsed, ErrorCode::control_held, label(*holder_) + " holds control",
                           "control");
      }
      holder_ = client_id;
      holder_heard_ = now;
      last_command_.reset();
      took = true;
    } else if (!op.control && holder_ == client_id) {
      holder_.reset();
      last_command_.reset();
      released = true;
    }
    holder = holder_;
  }
  if (took) hand_over(true, who);
  if (released) hand_over(false, who);

  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("protocol").integer(kProtocolVersion);
  w.key("server").string("wheg");
  w.key("client").integer(client_id);
  w.key("control").boolean(holder == client_id);
  w.key("holder");
  if (holder) {
    w.integer(*holder);
  } else {
    w.null();
  }
  w.key("token_required").boolean(!token_.empty());
  w.key("ops").begin_array();
  for (const auto name : kOps) w.string(name);
  w.end_array();
  w.key("streams").begin_array();
  for (std::size_t i = 0; i < kStreamCount; ++i) w.string(to_string(static_cast<Stream>(i)));
  w.end_array();
  w.key("limits").begin_object();
  w.key("max_message_bytes").integer(kMaxMessageBytes);
  w.key("rate_hz").begin_array().exact(kRateHzMin).exact(kRateHzMax).end_array();
  w.key("deadman_s").begin_array().exact(kDeadmanMinS).exact(kDeadmanMaxS).end_array();
  w.key("sim_steps_max").integer(kMaxSimSteps);
  w.key("lease_s").exact(std::chrono::duration<double>(lease_).count());
  w.end_object();
  w.key("drive").raw(encode_limits(session_.drive_limits()));
  w.key("period_s").exact(session_.status().period_s);
  w.end_object();
  return encode_ok(parsed.id, parsed.op, out);
}

std::string Dispatcher::drive(const Parsed& parsed, const DriveOp& op, SteadyTime now) {
  DriveCommand current;
  {
    const std::lock_guard lock(mutex_);
    if (last_command_) {
      current = *last_command_;
    } else if (const auto snapshot = session_.latest()) {
      current = snapshot->command;
    }
  }
  const DriveCommand command = resolve_drive(op, current);
  if (auto error = check_drive(command, session_.drive_limits())) {
    return encode_error(parsed.id, parsed.op, *error);
  }
  if (const auto status = session_.drive(DriveRequest{command, op.deadman_s, now}); !status) {
    return session_error(parsed, status.error());
  }
  {
    const std::lock_guard lock(mutex_);
    last_command_ = command;
  }
  return encode_ok(parsed.id, parsed.op, encode_drive_result(command, op.deadman_s));
}

std::string Dispatcher::get(const Parsed& parsed, const GetOp& op) {
  switch (op.what) {
    case GetWhat::status:
      return encode_ok(parsed.id, parsed.op, encode_status(session_.status()));
    case GetWhat::controllers:
      return encode_ok(parsed.id, parsed.op, encode_controllers(session_.controllers()));
    case GetWhat::scenes: {
      const SimulationControl* sim = session_.simulation();
      return encode_ok(parsed.id, parsed.op,
                       encode_scenes(sim != nullptr ? sim->scenes() : std::vector<std::string>{}));
    }
    case GetWhat::scene:
    case GetWhat::robot: {
      const std::string text =
          op.what == GetWhat::scene ? session_.scene_json() : session_.robot_json();
      // Spliced into the reply as is, so it must be one JSON value.
      if (!nlohmann::json::accept(text)) {
        return error_reply(parsed, ErrorCode::internal, "the session produced invalid JSON");
      }
      return encode_ok(parsed.id, parsed.op, text);
    }
  }
  return error_reply(parsed, ErrorCode::internal, "unhandled get");
}

}  // namespace wheg::net
