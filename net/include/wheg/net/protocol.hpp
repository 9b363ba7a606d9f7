#pragma once
// The wheg.v1 JSON protocol as pure functions: text -> typed request, values -> text.
// No sockets, no session state; docs/api.md is the user-facing description.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <wheg/core/drive_command.hpp>
#include <wheg/core/session.hpp>

namespace wheg::net {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::string_view kSubprotocol = "wheg.v1";
inline constexpr std::size_t kMaxMessageBytes = std::size_t{1} << 20;  // one client message
inline constexpr int kMaxJsonDepth = 32;                               // nesting of objects/arrays

// Bounds of the request fields (docs/api.md, "Limits").
inline constexpr double kRateHzMin = 0.1;
inline constexpr double kRateHzMax = 100.0;
inline constexpr double kDefaultRateHz = 30.0;
inline constexpr double kDeadmanMinS = 0.05;
inline constexpr double kDeadmanMaxS = 5.0;
inline constexpr double kDefaultDeadmanS = 0.5;
inline constexpr std::uint32_t kMaxSimSteps = 100000;
inline constexpr double kSimRateMax = 100.0;
inline constexpr double kMaxCoordinateM = 1000.0;
inline constexpr double kMaxSizeM = 20.0;
inline constexpr double kMaxRadiusM = 5.0;
inline constexpr double kMaxLengthM = 50.0;
inline constexpr double kMaxYawRad = 6.2831853071795865;
inline constexpr std::size_t kMaxNameChars = 64;
inline constexpr std::size_t kMaxTokenChars = 256;
inline constexpr std::size_t kMaxSceneNameChars = 256;
// A scene op's name: [A-Za-z0-9_-]{1,64}, a scene of the asset scenes folder; never a path.
inline constexpr std::size_t kMaxSceneNameShapeChars = 64;
inline constexpr std::size_t kMaxFileChars = 128;
inline constexpr std::size_t kMaxParams = 64;
inline constexpr std::size_t kMaxIdChars = 64;

enum class ErrorCode {
  bad_json = 0,  // not JSON, or nested too deep
  bad_request,   // not an object, unknown field, conflicting fields
  unknown_op,
  bad_type,  // a field of the wrong JSON type (null included)
  missing_field,
  bad_value,             // a string outside its allowed set ("mode": "flying")
  out_of_range,          // a number outside its range, not finite, or too long a string
  too_large,             // a message over kMaxMessageBytes
  binary_frame,          // binary websocket frames are not part of wheg.v1
  unsupported_protocol,  // hello with another protocol version
  unauthorized,          // control needs a token and this one is missing or wrong
  control_held,          // another client holds control
  not_in_control,        // this op needs control: hello with "control": true first
  unknown_name,          // no such controller, parameter, scene or obstacle
  rejected,              // the session refused (its message says why)
  busy,                  // too many requests waiting; try again
  internal,
};
std::string_view to_string(ErrorCode code);

struct ProtocolError {
  ErrorCode code = ErrorCode::internal;
  std::string message;
  std::string field;  // JSON path of the offending field ("v", "params.k", "p[2]"), or ""
};

enum class Stream { state = 0, controller, contacts, events };
inline constexpr std::size_t kStreamCount = 4;
std::string_view to_string(Stream stream);
std::optional<Stream> parse_stream(std::string_view text);

enum class GetWhat { status = 0, scene, robot, controllers, scenes };
std::string_view to_string(GetWhat what);

std::string_view to_string(SimActionKind kind);

struct HelloOp {
  int protocol = kProtocolVersion;
  std::optional<std::string> token;
  bool control = false;  // true: take control; false: give it back if held
  std::string name;      // a label for logs and events
};
struct SubscribeOp {
  std::vector<Stream> streams;    // at least one, no duplicates
  std::optional<double> rate_hz;  // telemetry rate for these streams, default kDefaultRateHz
};
struct UnsubscribeOp {
  std::vector<Stream> streams;  // empty: every stream
};
struct DriveOp {
  double v_m_s = 0.0;
  double w_rad_s = 0.0;
  std::optional<double> h_m;      // absent: keep the current height
  std::optional<WheelMode> mode;  // absent: keep the current mode
  double deadman_s = kDefaultDeadmanS;
};
struct SimOp {
  SimAction action;
};
struct ControllerOp {
  ControllerChange change;
};
struct SceneOp {
  SceneSource source;
};
struct SpawnOp {
  ObstacleSpec spec;
};
struct RemoveOp {
  std::string id;  // the "obstacle" field
};
struct GetOp {
  GetWhat what = GetWhat::status;
};
struct RecordOp {
  RecordRequest request;
};

using Request = std::variant<HelloOp, SubscribeOp, UnsubscribeOp, DriveOp, SimOp, ControllerOp,
                             SceneOp, SpawnOp, RemoveOp, GetOp, RecordOp>;

// The outcome of reading one client message.
struct Parsed {
  std::string id;  // the request's "id" as JSON text ("7", "\"a\""); empty when absent
  std::string op;  // the "op" as sent, when it was a string
  std::optional<Request> request;  // set on success
  ProtocolError error;             // meaningful when !request
  bool ok() const { return request.has_value(); }
};

// Never throws; any text (including invalid UTF-8 and huge inputs) gives a Parsed.
Parsed parse_request(std::string_view text);

// --- checks that need the session's view -------------------------------------------------

// The full command: h and mode taken from `current` when the request leaves them out.
DriveCommand resolve_drive(const DriveOp& op, const DriveCommand& current);
std::optional<ProtocolError> check_drive(const DriveCommand& command, const DriveLimits& limits);
// Names and ranges against the controllers' schemas.
std::optional<ProtocolError> check_controller_change(const ControllerChange& change,
                                                     const ControllerList& controllers);

// --- server -> client ----------------------------------------------------------------------

// {"op":"reply","id":<id>,"re":<op>,"ok":true,"result":<result_json>}; id and re left out
// when empty. result_json must be valid JSON text.
std::string encode_ok(std::string_view id, std::string_view op, std::string_view result_json);
// {"op":"reply","id":<id>,"re":<op>,"ok":false,"error":{"code","message","field"}}
std::string encode_error(std::string_view id, std::string_view op, const ProtocolError& error);

// Telemetry frames. The *_into forms append to `out` (reuse its capacity on hot paths).
void encode_state_into(const Snapshot& snapshot, std::string& out);
std::string encode_state(const Snapshot& snapshot);
std::string encode_controller_frame(const Snapshot& snapshot);
std::string encode_contacts_frame(const Snapshot& snapshot);
// `missed`: events lost before this one (the log overflowed); left out when 0.
std::string encode_event_frame(const SessionEvent& event, std::uint64_t missed = 0);

// Result bodies (JSON text) of the replies.
std::string encode_status(const SessionStatus& status);
std::string encode_controllers(const ControllerList& controllers);
std::string encode_scenes(const std::vector<std::string>& scenes);
// With `data_url` ("/data/"), the result also carries "url": data_url + file.
std::string encode_record(const RecordInfo& info, std::string_view data_url = {});
std::string encode_drive_result(const DriveCommand& command, double deadman_s);
std::string encode_limits(const DriveLimits& limits);

// Escapes `text` as a JSON string literal (with quotes); invalid UTF-8 becomes U+FFFD.
void append_json_string(std::string& out, std::string_view text);

}  // namespace wheg::net
