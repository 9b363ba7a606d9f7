// Values -> protocol text. Hand-written (see json_writer.hpp) because the state frame is
// encoded once per tick for every stream and must stay far below a tick's budget.

#include <cstdint>
#include <string>

#include <wheg/net/protocol.hpp>

#include "json_writer.hpp"

namespace wheg::net {
namespace {

using detail::JsonWriter;

constexpr char kHex[] = "0123456789abcdef";

// Length of the valid UTF-8 sequence starting at text[i], or 0 when it is not valid.
std::size_t utf8_sequence(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  std::uint32_t code = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    code = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    code = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    code = c & 0x07u;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  // Overlong forms, surrogates and values past U+10FFFF are not UTF-8.
  if ((n == 3 && code < 0x800) || (n == 4 && code < 0x10000) || code > 0x10FFFF ||
      (code >= 0xD800 && code <= 0xDFFF)) {
    return 0;
  }
  return n;
}

void write_command(JsonWriter& w, const DriveCommand& command) {
  w.begin_object();
  w.key("v").number(command.v_m_s);
  w.key("w").number(command.w_rad_s);
  w.key("h").number(command.h_m);
  w.key("mode").string(to_string(command.mode));
  w.end_object();
}

void write_frame_head(JsonWriter& w, std::string_view op, const Snapshot& s) {
  w.key("op").string(op);
  w.key("seq").integer(s.seq);
  w.key("t").exact(s.state.t_s);
}

}  // namespace

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8_sequence(text, i);
      if (n == 0) {
        out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
        ++i;
      } else {
        out.append(text.substr(i, n));
        i += n;
      }
      continue;
    }
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out += kHex[c >> 4];
          out += kHex[c & 0x0F];
        } else {
          out += static_cast<char>(c);
        }
    }
    ++i;
  }
  out += '"';
}

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::bad_json:
      return "bad_json";
    case ErrorCode::bad_request:
      return "bad_request";
    case ErrorCode::unknown_op:
      return "unknown_op";
    case ErrorCode::bad_type:
      return "bad_type";
    case ErrorCode::missing_field:
      return "missing_field";
    case ErrorCode::bad_value:
      return "bad_value";
    case ErrorCode::out_of_range:
      return "out_of_range";
    case ErrorCode::too_large:
      return "too_large";
    case ErrorCode::binary_frame:
      return "binary_frame";
    case ErrorCode::unsupported_protocol:
      return "unsupported_protocol";
    case ErrorCode::unauthorized:
      return "unauthorized";
    case ErrorCode::control_held:
      return "control_held";
    case ErrorCode::not_in_control:
      return "not_in_control";
    case ErrorCode::unknown_name:
      return "unknown_name";
    case ErrorCode::rejected:
      return "rejected";
    case ErrorCode::busy:
      return "busy";
    case ErrorCode::internal:
      return "internal";
  }
  return "internal";
}

std::string_view to_string(Stream stream) {
  switch (stream) {
    case Stream::state:
      return "state";
    case Stream::controller:
      return "controller";
    case Stream::contacts:
      return "contacts";
    case Stream::events:
      return "events";
  }
  return "state";
}

std::optional<Stream> parse_stream(std::string_view text) {
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    const auto stream = static_cast<Stream>(i);
    if (text == to_string(stream)) return stream;
  }
  return std::nullopt;
}

std::string_view to_string(GetWhat what) {
  switch (what) {
    case GetWhat::status:
      return "status";
    case GetWhat::scene:
      return "scene";
    case GetWhat::robot:
      return "robot";
    case GetWhat::controllers:
      return "controllers";
    case GetWhat::scenes:
      return "scenes";
  }
  return "status";
}

std::string_view to_string(SimActionKind kind) {
  switch (kind) {
    case SimActionKind::pause:
      return "pause";
    case SimActionKind::resume:
      return "resume";
    case SimActionKind::step:
      return "step";
    case SimActionKind::reset:
      return "reset";
    case SimActionKind::rate:
      return "rate";
  }
  return "pause";
}

std::string encode_ok(std::string_view id, std::string_view op, std::string_view result_json) {
  std::string out;
  out.reserve(48 + id.size() + op.size() + result_json.size());
  JsonWriter w(out);
  w.begin_object();
  w.key("op").string("reply");
  if (!id.empty()) w.key("id").raw(id);
  if (!op.empty()) w.key("re").string(op);
  w.key("ok").boolean(true);
  w.key("result").raw(result_json.empty() ? std::string_view("{}") : result_json);
  w.end_object();
  return out;
}

std::string encode_error(std::string_view id, std::string_view op, const ProtocolError& error) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("op").string("reply");
  if (!id.empty()) w.key("id").raw(id);
  if (!op.empty()) w.key("re").string(op);
  w.key("ok").boolean(false);
  w.key("error").begin_object();
  w.key("code").string(to_string(error.code));
  w.key("message").string(error.message);
  w.key("field").string(error.field);
  w.end_object();
  w.end_object();
  return out;
}

void encode_state_into(const Snapshot& s, std::string& out) {
  JsonWriter w(out);
  w.begin_object();
  write_frame_head(w, "state", s);
  w.key("pose");
  if (s.state.has_body_pose) {
    w.begin_object();
    w.key("p").numbers(s.state.body_pose.p_world_body_m);
    w.key("q").numbers(s.state.body_pose.q_world_body);
    w.end_object();
  } else {
    w.null();
  }
  w.key("hubs").begin_array();
  for (const auto& hub : s.state.hubs) {
    w.begin_object();
    w.key("pos").number(hub.pos_rad);
    w.key("vel").number(hub.vel_rad_s);
    w.end_object();
  }
  w.end_array();
  w.key("targets").begin_object();
  w.key("pos").numbers(s.targets.pos_rad);
  w.key("vel").numbers(s.targets.vel_rad_s);
  w.end_object();
  w.key("command");
  write_command(w, s.command);
  w.key("deadman").boolean(s.deadman_stopped);
  w.key("parts").begin_array();
  for (const auto& part : s.parts) {
    w.begin_array();
    for (const double x : part.p_world_m) w.number(x);
    for (const double x : part.q_world) w.number(x);
    w.end_array();
  }
  w.end_array();
  w.key("rtf").number(s.real_time_factor, 4);
  w.key("rate").number(s.rate);
  w.key("paused").boolean(s.paused);
  w.key("scene_rev").integer(s.scene_revision);
  w.end_object();
}

std::string encode_state(const Snapshot& snapshot) {
  std::string out;
  out.reserve(1024 + snapshot.parts.size() * 96);
  encode_state_into(snapshot, out);
  return out;
}

std::string encode_controller_frame(const Snapshot& s) {
  std::string out;
  out.reserve(128 + s.controller_state_values.size() * 32);
  JsonWriter w(out);
  w.begin_object();
  write_frame_head(w, "controller", s);
  w.key("name").string(s.controller);
  w.key("names").begin_array();
  if (s.controller_state_names) {
    for (const auto& name : *s.controller_state_names) w.string(name);
  }
  w.end_array();
  w.key("values").begin_array();
  for (const double v : s.controller_state_values) w.number(v);
  w.end_array();
  w.end_object();
  return out;
}

std::string encode_contacts_frame(const Snapshot& s) {
  std::string out;
  out.reserve(96 + s.contacts.size() * 128);
  JsonWriter w(out);
  w.begin_object();
  write_frame_head(w, "contacts", s);
  w.key("contacts").begin_array();
  for (const auto& c : s.contacts) {
    w.begin_object();
    w.key("wheel").integer(c.wheel);
    w.key("arc").integer(c.arc);
    w.key("f").numbers(c.force_world_n);
    w.key("p").numbers(c.point_world_m);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return out;
}

std::string encode_event_frame(const SessionEvent& event, std::uint64_t missed) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("op").string("event");
  w.key("seq").integer(event.seq);
  w.key("t").exact(event.t_s);
  w.key("kind").string(to_string(event.kind));
  w.key("code").string(event.code);
  w.key("source").string(event.source);
  w.key("message").string(event.message);
  if (missed > 0) w.key("missed").integer(missed);
  w.end_object();
  return out;
}

std::string encode_status(const SessionStatus& s) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("t").exact(s.t_s);
  w.key("seq").integer(s.seq);
  w.key("period_s").exact(s.period_s);
  w.key("paused").boolean(s.paused);
  w.key("rate").number(s.rate);
  w.key("rtf").number(s.real_time_factor, 4);
  w.key("tick_periods").integer(s.tick_periods);
  w.key("tick_period_error_p99_s").number(s.tick_period_error_p99_s);
  w.key("tick_period_error_max_s").number(s.tick_period_error_max_s);
  w.key("robot").string(s.robot);
  w.key("scene").string(s.scene);
  w.key("controller").string(s.controller);
  w.key("recording").boolean(s.recording);
  w.key("record_file").string(s.record_file);
  w.key("faulted").boolean(s.faulted);
  w.key("fault").string(s.fault);
  w.end_object();
  return out;
}

std::string encode_controllers(const ControllerList& list) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("current").string(list.current);
  w.key("values").begin_object();
  // Parameter names come from plugins: escaped, unlike our own literal keys.
  for (const auto& value : list.values) w.escaped_key(value.name).exact(value.value);
  w.end_object();
  w.key("available").begin_array();
  for (const auto& info : list.available) {
    w.begin_object();
    w.key("name").string(info.name);
    w.key("description").string(info.description);
    w.key("params").begin_array();
    for (const auto& p : info.params) {
      w.begin_object();
      w.key("name").string(p.name);
      w.key("unit").string(p.unit);
      w.key("description").string(p.description);
      w.key("default").exact(p.default_value);
      w.key("min").exact(p.min);
      w.key("max").exact(p.max);
      w.end_object();
    }
    w.end_array();
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return out;
}

std::string encode_scenes(const std::vector<std::string>& scenes) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("scenes").begin_array();
  for (const auto& name : scenes) w.string(name);
  w.end_array();
  w.end_object();
  return out;
}

std::string encode_record(const RecordInfo& info, std::string_view data_url) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("recording").boolean(info.recording);
  w.key("file").string(info.file);
  w.key("rows").integer(info.rows);
  if (!data_url.empty() && !info.file.empty()) {
    w.key("url").string(std::string(data_url) + info.file);
  }
  w.end_object();
  return out;
}

std::string encode_drive_result(const DriveCommand& command, double deadman_s) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("command");
  write_command(w, command);
  w.key("deadman_s").exact(deadman_s);
  w.end_object();
  return out;
}

std::string encode_limits(const DriveLimits& limits) {
  std::string out;
  JsonWriter w(out);
  w.begin_object();
  w.key("v_max").exact(limits.v_max_m_s);
  w.key("w_max").exact(limits.w_max_rad_s);
  w.key("h_min").exact(limits.h_min_m);
  w.key("h_max").exact(limits.h_max_m);
  w.end_object();
  return out;
}

}  // namespace wheg::net
