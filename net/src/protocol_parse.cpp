// Client message -> typed request. Every check names the field it refuses, and the first
// failure wins; nothing here throws out (nlohmann's exceptions are caught at the top).

#include <algorithm>
#include <cmath>
#include <exception>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include <wheg/net/protocol.hpp>

namespace wheg::net {
namespace {

using json = nlohmann::json;

std::string json_type_name(const json& value) {
  if (value.is_null()) return "null";
  if (value.is_boolean()) return "a boolean";
  if (value.is_number()) return "a number";
  if (value.is_string()) return "a string";
  if (value.is_array()) return "an array";
  if (value.is_object()) return "an object";
  return "something else";
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return value != value ? "NaN" : (value > 0 ? "inf" : "-inf");
  std::string out;
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%g", value);
  out.assign(buffer, static_cast<std::size_t>(std::max(n, 0)));
  return out;
}

// Deepest nesting of arrays and objects, outside strings; stops early past `limit` so that a
// hostile megabyte of '[' costs one pass and no recursion anywhere.
int nesting_depth(std::string_view text, int limit) {
  int depth = 0;
  int deepest = 0;
  bool in_string = false;
  bool escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// Reads the fields of one JSON object, remembering which keys it looked at so that the
// rest can be refused as unknown. The first error is kept; later reads return nullopt.
class Fields {
 public:
  Fields(const json& object, std::string prefix) : object_(object), prefix_(std::move(prefix)) {}

  bool failed() const { return error_.has_value(); }
  ProtocolError take_error() { return std::move(*error_); }

  void fail(ErrorCode code, std::string_view key, std::string message) {
    if (!error_) error_ = ProtocolError{code, std::move(message), path(key)};
  }
  std::string path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }

  bool has(std::string_view key) {
    mark(key);
    return object_.contains(key);
  }

  const json* find(std::string_view key, bool required) {
    mark(key);
    const auto it = object_.find(key);
    if (it == object_.end()) {
      if (required) fail(ErrorCode::missing_field, key, "required");
      return nullptr;
    }
    return &*it;
  }

  std::optional<double> number(std::string_view key, bool required, double min, double max,
                               std::string_view unit = {}) {
    const json* value = find(key, required);
    if (!value || failed()) return std::nullopt;
    return check_number(*value, key, min, max, unit);
  }

  std::optional<double> check_number(const json& value, std::string_view key, double min,
                                     double max, std::string_view unit = {}) {
    if (!value.is_number()) {
      fail(ErrorCode::bad_type, key, "expected a number, got " + json_type_name(value));
      return std::nullopt;
    }
    const double x = value.get<double>();
    if (!std::isfinite(x) || x < min || x > max) {
      std::string message =
          "must be a finite number in [" + format_number(min) + ", " + format_number(max) + "]";
      if (!unit.empty()) message += " " + std::string(unit);
      fail(ErrorCode::out_of_range, key, std::move(message));
      return std::nullopt;
    }
    return x;
  }

  // Integers; a float with an integral value is accepted (some clients send 5.0).
  std::optional<std::uint64_t> integer(std::string_view key, bool required, std::uint64_t min,
                                       std::uint64_t max) {
    const json* value = find(key, required);
    if (!value || failed()) return std::nullopt;
    const std::string range =
        "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (value->is_number_unsigned()) {
      const auto x = value->get<std::uint64_t>();
      if (x < min || x > max) {
        fail(ErrorCode::out_of_range, key, range);
        return std::nullopt;
      }
      return x;
    }
    if (value->is_number_integer()) {
      const auto x = value->get<std::int64_t>();
      if (x < 0 || static_cast<std::uint64_t>(x) < min || static_cast<std::uint64_t>(x) > max) {
        fail(ErrorCode::out_of_range, key, range);
        return std::nullopt;
      }
      return static_cast<std::uint64_t>(x);
    }
    if (value->is_number_float()) {
      const double x = value->get<double>();
      // 2^64 as a double: anything at or above it does not fit.
      constexpr double kTwo64 = 18446744073709551616.0;
      if (!std::isfinite(x) || x != std::floor(x) || x < 0.0 || x >= kTwo64 ||
          static_cast<std::uint64_t>(x) < min || static_cast<std::uint64_t>(x) > max) {
        fail(ErrorCode::out_of_range, key, range);
        return std::nullopt;
      }
      return static_cast<std::uint64_t>(x);
    }
    fail(ErrorCode::bad_type, key, "expected an integer, got " + json_type_name(*value));
    return std::nullopt;
  }

  std::optional<std::string> string(std::string_view key, bool required, std::size_t max_chars,
                                    bool allow_empty = false) {
    const json* value = find(key, required);
    if (!value || failed()) return std::nullopt;
    if (!value->is_string()) {
      fail(ErrorCode::bad_type, key, "expected a string, got " + json_type_name(*value));
      return std::nullopt;
    }
    const auto& text = value->get_ref<const std::string&>();
    if (text.size() > max_chars) {
      fail(ErrorCode::out_of_range, key, "longer than " + std::to_string(max_chars) + " bytes");
      return std::nullopt;
    }
    if (!allow_empty && text.empty()) {
      fail(ErrorCode::out_of_range, key, "must not be empty");
      return std::nullopt;
    }
    return text;
  }

  std::optional<bool> boolean(std::string_view key, bool required) {
    const json* value = find(key, required);
    if (!value || failed()) return std::nullopt;
    if (!value->is_boolean()) {
      fail(ErrorCode::bad_type, key, "expected true or false, got " + json_type_name(*value));
      return std::nullopt;
    }
    return value->get<bool>();
  }

  // A string from a fixed set; `names` lists the allowed values in order of the enum.
  std::optional<std::size_t> choice(std::string_view key, bool required,
                                    std::initializer_list<std::string_view> names) {
    const auto text = string(key, required, kMaxNameChars, true);
    if (!text) return std::nullopt;
    std::size_t index = 0;
    for (const auto name : names) {
      if (*text == name) return index;
      ++index;
    }
    std::string allowed;
    for (const auto name : names) {
      if (!allowed.empty()) allowed += ", ";
      allowed += name;
    }
    fail(ErrorCode::bad_value, key, "must be one of " + allowed);
    return std::nullopt;
  }

  // A fixed-length array of numbers, each in [min, max].
  template <std::size_t N>
  std::optional<std::array<double, N>> vector(std::string_view key, bool required, double min,
                                              double max, std::string_view unit) {
    const json* value = find(key, required);
    if (!value || failed()) return std::nullopt;
    if (!value->is_array() || value->size() != N) {
      fail(ErrorCode::bad_type, key, "expected an array of " + std::to_string(N) + " numbers");
      return std::nullopt;
    }
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const std::string item = std::string(key) + "[" + std::to_string(i) + "]";
      const auto x = check_number((*value)[i], item, min, max, unit);
      if (!x) return std::nullopt;
      out[i] = *x;
    }
    return out;
  }

  // Keys present but not looked at: typos should not pass silently.
  void refuse_unknown() {
    if (failed()) return;
    for (const auto& item : object_.items()) {
      if (std::find(known_.begin(), known_.end(), item.key()) == known_.end()) {
        fail(ErrorCode::bad_request, item.key(), "unknown field");
        return;
      }
    }
  }

  // A key this op does not take in this form ("steps" with action "pause").
  void refuse_if_present(std::string_view key, std::string_view why) {
    mark(key);
    if (!failed() && object_.contains(key)) fail(ErrorCode::bad_request, key, std::string(why));
  }

 private:
  void mark(std::string_view key) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  }

  const json& object_;
  std::string prefix_;
  std::vector<std::string> known_;
  std::optional<ProtocolError> error_;
};

// Each op reader fills its request or leaves an error in `fields`.
using Reader = std::optional<Request> (*)(Fields& fields);

std::optional<Request> read_hello(Fields& f) {
  HelloOp op;
  if (const auto protocol = f.integer("protocol", false, 0, 1000000)) {
    op.protocol = static_cast<int>(*protocol);
  }
  if (auto token = f.string("token", false, kMaxTokenChars, true)) op.token = std::move(token);
  if (const auto control = f.boolean("control", false)) op.control = *control;
  if (auto name = f.string("name", false, kMaxNameChars, true)) op.name = std::move(*name);
  if (f.failed()) return std::nullopt;
  if (op.protocol != kProtocolVersion) {
    f.fail(ErrorCode::unsupported_protocol, "protocol",
           "this server speaks protocol " + std::to_string(kProtocolVersion));
    return std::nullopt;
  }
  return op;
}

std::optional<std::vector<Stream>> read_streams(Fields& f, bool required) {
  const json* value = f.find("streams", required);
  if (!value || f.failed()) return std::nullopt;
  if (!value->is_array()) {
    f.fail(ErrorCode::bad_type, "streams", "expected an array of stream names");
    return std::nullopt;
  }
  if (value->empty() || value->size() > kStreamCount) {
    f.fail(ErrorCode::out_of_range, "streams",
           "must list 1 to " + std::to_string(kStreamCount) + " streams");
    return std::nullopt;
  }
  std::vector<Stream> streams;
  for (std::size_t i = 0; i < value->size(); ++i) {
    const std::string item = "streams[" + std::to_string(i) + "]";
    const json& entry = (*value)[i];
    if (!entry.is_string()) {
      f.fail(ErrorCode::bad_type, item, "expected a stream name, got " + json_type_name(entry));
      return std::nullopt;
    }
    const auto stream = parse_stream(entry.get_ref<const std::string&>());
    if (!stream) {
      f.fail(ErrorCode::bad_value, item, "must be one of state, controller, contacts, events");
      return std::nullopt;
    }
    if (std::find(streams.begin(), streams.end(), *stream) != streams.end()) {
      f.fail(ErrorCode::bad_request, item, "listed twice");
      return std::nullopt;
    }
    streams.push_back(*stream);
  }
  return streams;
}

std::optional<Request> read_subscribe(Fields& f) {
  SubscribeOp op;
  if (auto streams = read_streams(f, true)) op.streams = std::move(*streams);
  op.rate_hz = f.number("rate_hz", false, kRateHzMin, kRateHzMax, "Hz");
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_unsubscribe(Fields& f) {
  UnsubscribeOp op;
  if (auto streams = read_streams(f, false)) op.streams = std::move(*streams);
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_drive(Fields& f) {
  DriveOp op;
  // Ranges against the robot come later (check_drive); here only sanity and finiteness.
  constexpr double kHuge = 1e6;
  if (const auto v = f.number("v", true, -kHuge, kHuge, "m/s")) op.v_m_s = *v;
  if (const auto w = f.number("w", true, -kHuge, kHuge, "rad/s")) op.w_rad_s = *w;
  op.h_m = f.number("h", false, -kHuge, kHuge, "m");
  if (const auto mode = f.choice("mode", false, {"rolling", "legged"})) {
    op.mode = *mode == 0 ? WheelMode::rolling : WheelMode::legged;
  }
  if (const auto deadman = f.number("deadman_s", false, kDeadmanMinS, kDeadmanMaxS, "s")) {
    op.deadman_s = *deadman;
  }
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_sim(Fields& f) {
  const auto action = f.choice("action", true, {"pause", "resume", "step", "reset", "rate"});
  if (!action) return std::nullopt;
  SimOp op;
  op.action.kind = static_cast<SimActionKind>(*action);
  const auto kind = op.action.kind;
  if (kind == SimActionKind::step) {
    if (const auto steps = f.integer("steps", false, 1, kMaxSimSteps)) {
      op.action.steps = static_cast<std::uint32_t>(*steps);
    }
  } else {
    f.refuse_if_present("steps", "only with action step");
  }
  if (kind == SimActionKind::rate) {
    if (const auto rate = f.number("rate", true, 0.0, kSimRateMax, "(0: as fast as possible)")) {
      op.action.rate = *rate;
    }
  } else {
    f.refuse_if_present("rate", "only with action rate");
  }
  if (kind == SimActionKind::reset) {
    op.action.seed = f.integer("seed", false, 0, std::numeric_limits<std::uint64_t>::max());
  } else {
    f.refuse_if_present("seed", "only with action reset");
  }
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_controller(Fields& f) {
  ControllerOp op;
  op.change.name = f.string("name", false, kMaxNameChars);
  if (const json* params = f.find("params", false); params && !f.failed()) {
    if (!params->is_object()) {
      f.fail(ErrorCode::bad_type, "params", "expected an object of name: number");
      return std::nullopt;
    }
    if (params->size() > kMaxParams) {
      f.fail(ErrorCode::out_of_range, "params",
             "more than " + std::to_string(kMaxParams) + " parameters");
      return std::nullopt;
    }
    for (const auto& item : params->items()) {
      const std::string field = "params." + item.key();
      if (item.key().empty() || item.key().size() > kMaxNameChars) {
        f.fail(ErrorCode::out_of_range, field, "parameter names are 1 to 64 bytes");
        return std::nullopt;
      }
      const auto value = f.check_number(item.value(), field, -std::numeric_limits<double>::max(),
                                        std::numeric_limits<double>::max());
      if (!value) return std::nullopt;
      op.change.params.push_back(ParamValue{item.key(), *value});
    }
  }
  if (f.failed()) return std::nullopt;
  if (!op.change.name && !f.has("params")) {
    f.fail(ErrorCode::missing_field, "name", "give name, params or both");
    return std::nullopt;
  }
  return op;
}

bool is_scene_name(std::string_view name) {
  return !name.empty() && name.size() <= kMaxSceneNameShapeChars &&
         std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) != 0 || c == '_' || c == '-'; });
}

std::optional<Request> read_scene(Fields& f) {
  SceneOp op;
  const bool has_name = f.has("name");
  const bool has_scene = f.has("scene");
  if (has_name == has_scene) {
    f.fail(has_name ? ErrorCode::bad_request : ErrorCode::missing_field, "name",
           "give exactly one of name or scene");
    return std::nullopt;
  }
  if (has_name) {
    if (auto name = f.string("name", true, kMaxSceneNameChars)) {
      if (!is_scene_name(*name)) {
        f.fail(ErrorCode::bad_value, "name",
               "a scene name of the server's scenes folder (get scenes lists them): 1 to 64 "
               "letters, digits, '_' or '-'; paths and files are not accepted over the API");
      }
      op.source.name = std::move(*name);
    }
  } else {
    const json* scene = f.find("scene", true);
    if (scene && !scene->is_object()) {
      f.fail(ErrorCode::bad_type, "scene", "expected a scene object");
    } else if (scene) {
      op.source.inline_json = scene->dump(-1, ' ', false, json::error_handler_t::replace);
    }
  }
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_spawn(Fields& f) {
  const auto kind = f.choice("kind", true, {"box", "step", "pipe", "rock"});
  if (!kind) return std::nullopt;
  SpawnOp op;
  op.spec.kind = static_cast<ObstacleKind>(*kind);
  if (const auto p = f.vector<3>("p", true, -kMaxCoordinateM, kMaxCoordinateM, "m")) {
    op.spec.p_world_m = *p;
  }
  if (const auto yaw = f.number("yaw", false, -kMaxYawRad, kMaxYawRad, "rad")) {
    op.spec.yaw_rad = *yaw;
  }
  if (op.spec.kind == ObstacleKind::pipe) {
    f.refuse_if_present("size", "pipes take radius and length");
    if (const auto r = f.number("radius", true, 1e-3, kMaxRadiusM, "m")) op.spec.radius_m = *r;
    if (const auto l = f.number("length", true, 1e-3, kMaxLengthM, "m")) op.spec.length_m = *l;
  } else {
    f.refuse_if_present("radius", "only pipes take a radius");
    f.refuse_if_present("length", "only pipes take a length");
    if (const auto size = f.vector<3>("size", true, 1e-3, kMaxSizeM, "m")) op.spec.size_m = *size;
  }
  if (op.spec.kind == ObstacleKind::rock) {
    if (const auto seed = f.integer("seed", false, 0, std::numeric_limits<std::uint64_t>::max())) {
      op.spec.seed = *seed;
    }
  } else {
    f.refuse_if_present("seed", "only rocks take a seed");
  }
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_remove(Fields& f) {
  RemoveOp op;
  // Not "id": that is the envelope's request id.
  if (auto id = f.string("obstacle", true, kMaxNameChars)) op.id = std::move(*id);
  if (f.failed()) return std::nullopt;
  return op;
}

std::optional<Request> read_get(Fields& f) {
  const auto what = f.choice("what", true, {"status", "scene", "robot", "controllers", "scenes"});
  if (!what) return std::nullopt;
  return GetOp{static_cast<GetWhat>(*what)};
}

bool valid_record_file(std::string_view name) {
  if (name.size() < 5 || name.substr(name.size() - 4) != ".csv") return false;
  if (name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

std::optional<Request> read_record(Fields& f) {
  const auto action = f.choice("action", true, {"start", "stop"});
  if (!action) return std::nullopt;
  RecordOp op;
  op.request.start = *action == 0;
  if (op.request.start) {
    if (auto file = f.string("file", false, kMaxFileChars)) {
      if (!valid_record_file(*file)) {
        f.fail(ErrorCode::bad_value, "file",
               "a plain file name of letters, digits, '.', '_', '-' ending in .csv");
        return std::nullopt;
      }
      op.request.file = std::move(*file);
    }
  } else {
    f.refuse_if_present("file", "only with action start");
  }
  if (f.failed()) return std::nullopt;
  return op;
}

struct OpEntry {
  std::string_view name;
  Reader read;
};

constexpr std::array<OpEntry, 11> kOps{{
    {"hello", read_hello},
    {"subscribe", read_subscribe},
    {"unsubscribe", read_unsubscribe},
    {"drive", read_drive},
    {"sim", read_sim},
    {"controller", read_controller},
    {"scene", read_scene},
    {"spawn", read_spawn},
    {"remove", read_remove},
    {"get", read_get},
    {"record", read_record},
}};

Parsed fail(Parsed parsed, ErrorCode code, std::string message, std::string field = {}) {
  parsed.request.reset();
  parsed.error = ProtocolError{code, std::move(message), std::move(field)};
  return parsed;
}

Parsed parse_object(const json& message) {
  Parsed parsed;
  if (!message.is_object()) {
    return fail(std::move(parsed), ErrorCode::bad_request,
                "a message is a JSON object with an \"op\"");
  }
  // The id first, so that every later error can carry it.
  if (const auto it = message.find("id"); it != message.end() && !it->is_null()) {
    if (it->is_number_integer() || it->is_number_unsigned()) {
      parsed.id = it->dump();
    } else if (it->is_number_float() && std::isfinite(it->get<double>())) {
      parsed.id = it->dump();
    } else if (it->is_string() && it->get_ref<const std::string&>().size() <= kMaxIdChars) {
      parsed.id = it->dump(-1, ' ', false, json::error_handler_t::replace);
    } else {
      return fail(std::move(parsed), ErrorCode::bad_type,
                  "id must be a number or a string of at most 64 bytes", "id");
    }
  }
  const auto op_it = message.find("op");
  if (op_it == message.end()) {
    return fail(std::move(parsed), ErrorCode::missing_field, "required", "op");
  }
  if (!op_it->is_string()) {
    return fail(std::move(parsed), ErrorCode::bad_type,
                "expected a string, got " + json_type_name(*op_it), "op");
  }
  const auto& op = op_it->get_ref<const std::string&>();
  if (op.size() > kMaxNameChars) {
    return fail(std::move(parsed), ErrorCode::unknown_op, "no such op", "op");
  }
  parsed.op = op;
  const auto entry =
      std::find_if(kOps.begin(), kOps.end(), [&](const OpEntry& e) { return e.name == op; });
  if (entry == kOps.end()) {
    return fail(std::move(parsed), ErrorCode::unknown_op, "no such op: " + op, "op");
  }
  Fields fields(message, "");
  fields.has("id");
  fields.has("op");
  auto request = entry->read(fields);
  if (request) fields.refuse_unknown();
  if (fields.failed()) {
    parsed.error = fields.take_error();
    return parsed;
  }
  parsed.request = std::move(request);
  return parsed;
}

}  // namespace

Parsed parse_request(std::string_view text) {
  Parsed parsed;
  if (text.size() > kMaxMessageBytes) {
    return fail(std::move(parsed), ErrorCode::too_large,
                "messages are limited to " + std::to_string(kMaxMessageBytes) + " bytes");
  }
  if (nesting_depth(text, kMaxJsonDepth) > kMaxJsonDepth) {
    return fail(std::move(parsed), ErrorCode::bad_json,
                "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  try {
    const json message = json::parse(text.begin(), text.end());
    return parse_object(message);
  } catch (const json::out_of_range& e) {
    // nlohmann refuses numbers beyond double (1e400) while parsing.
    return fail(std::move(parsed), ErrorCode::out_of_range, "a number does not fit a double");
  } catch (const json::parse_error& e) {
    std::string message = "not valid JSON";
    message += " (at byte " + std::to_string(e.byte) + ")";
    return fail(std::move(parsed), ErrorCode::bad_json, std::move(message));
  } catch (const std::exception& e) {
    return fail(std::move(parsed), ErrorCode::internal, "could not read the message");
  }
}

DriveCommand resolve_drive(const DriveOp& op, const DriveCommand& current) {
  DriveCommand command;
  command.v_m_s = op.v_m_s;
  command.w_rad_s = op.w_rad_s;
  command.h_m = op.h_m.value_or(current.h_m);
  command.mode = op.mode.value_or(current.mode);
  return command;
}

std::optional<ProtocolError> check_drive(const DriveCommand& command, const DriveLimits& limits) {
  const auto range = [](double lo, double hi, const char* unit) {
    return "must be in [" + format_number(lo) + ", " + format_number(hi) + "] " + unit;
  };
  if (!std::isfinite(command.v_m_s) || std::abs(command.v_m_s) > limits.v_max_m_s) {
    return ProtocolError{ErrorCode::out_of_range, range(-limits.v_max_m_s, limits.v_max_m_s, "m/s"),
                         "v"};
  }
  if (!std::isfinite(command.w_rad_s) || std::abs(command.w_rad_s) > limits.w_max_rad_s) {
    return ProtocolError{ErrorCode::out_of_range,
                         range(-limits.w_max_rad_s, limits.w_max_rad_s, "rad/s"), "w"};
  }
  if (!std::isfinite(command.h_m) || command.h_m < limits.h_min_m || command.h_m > limits.h_max_m) {
    return ProtocolError{ErrorCode::out_of_range,
                         range(limits.h_min_m, limits.h_max_m, "m (what the kinematics reaches)"),
                         "h"};
  }
  return std::nullopt;
}

std::optional<ProtocolError> check_controller_change(const ControllerChange& change,
                                                     const ControllerList& controllers) {
  const std::string target = change.name.value_or(controllers.current);
  const auto info = std::find_if(controllers.available.begin(), controllers.available.end(),
                                 [&](const ControllerInfo& c) { return c.name == target; });
  if (info == controllers.available.end()) {
    std::string names;
    for (const auto& c : controllers.available) names += (names.empty() ? "" : ", ") + c.name;
    return ProtocolError{ErrorCode::unknown_name,
                         "no controller '" + target + "' (available: " + names + ")", "name"};
  }
  for (const auto& param : change.params) {
    const std::string field = "params." + param.name;
    const auto spec = std::find_if(info->params.begin(), info->params.end(),
                                   [&](const ParamSpec& s) { return s.name == param.name; });
    if (spec == info->params.end()) {
      return ProtocolError{ErrorCode::unknown_name, "no such parameter of " + target, field};
    }
    // The one range check (core/controller_params.hpp): the same text as the sessions'.
    if (const Status in_range = validate_param(*spec, param.value); !in_range) {
      return ProtocolError{ErrorCode::out_of_range, in_range.error().message, field};
    }
  }
  return std::nullopt;
}

}  // namespace wheg::net
