// The wheg.v1 protocol as pure functions: every op read into its typed request, every class
// of bad input refused with the right code and field, and the frames written back.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include <wheg/net/protocol.hpp>

namespace wheg::net {
namespace {

using Json = nlohmann::json;

template <typename T>
T parse_as(const std::string& text) {
  const Parsed parsed = parse_request(text);
  EXPECT_TRUE(parsed.ok()) << text << " -> " << parsed.error.field << ": " << parsed.error.message;
  if (!parsed.ok()) return T{};
  EXPECT_TRUE(std::holds_alternative<T>(*parsed.request)) << text;
  return std::holds_alternative<T>(*parsed.request) ? std::get<T>(*parsed.request) : T{};
}

void expect_error(const std::string& text, ErrorCode code, const std::string& field) {
  const Parsed parsed = parse_request(text);
  ASSERT_FALSE(parsed.ok()) << text;
  EXPECT_EQ(to_string(parsed.error.code), to_string(code)) << text << ": " << parsed.error.message;
  EXPECT_EQ(parsed.error.field, field) << text << ": " << parsed.error.message;
  EXPECT_FALSE(parsed.error.message.empty());
}

// --- every op ---------------------------------------------------------------------------

TEST(Protocol, Hello) {
  const auto op = parse_as<HelloOp>(
      R"({"op":"hello","id":1,"protocol":1,"token":"s3cret","control":true,"name":"web"})");
  EXPECT_EQ(op.protocol, 1);
  EXPECT_EQ(op.token.value_or(""), "s3cret");
  EXPECT_TRUE(op.control);
  EXPECT_EQ(op.name, "web");
  const auto bare = parse_as<HelloOp>(R"({"op":"hello"})");
  EXPECT_FALSE(bare.control);
  EXPECT_FALSE(bare.token.has_value());
  expect_error(R"({"op":"hello","protocol":2})", ErrorCode::unsupported_protocol, "protocol");
  expect_error(R"({"op":"hello","control":"yes"})", ErrorCode::bad_type, "control");
}

TEST(Protocol, SubscribeAndUnsubscribe) {
  const auto sub = parse_as<SubscribeOp>(
      R"({"op":"subscribe","streams":["state","events","contacts","controller"],"rate_hz":20})");
  ASSERT_EQ(sub.streams.size(), 4u);
  EXPECT_EQ(sub.streams[0], Stream::state);
  EXPECT_EQ(sub.streams[1], Stream::events);
  EXPECT_DOUBLE_EQ(sub.rate_hz.value_or(0), 20.0);
  EXPECT_FALSE(parse_as<SubscribeOp>(R"({"op":"subscribe","streams":["state"]})").rate_hz);
  EXPECT_TRUE(parse_as<UnsubscribeOp>(R"({"op":"unsubscribe"})").streams.empty());
  EXPECT_EQ(parse_as<UnsubscribeOp>(R"({"op":"unsubscribe","streams":["state"]})").streams.size(),
            1u);

  expect_error(R"({"op":"subscribe"})", ErrorCode::missing_field, "streams");
  expect_error(R"({"op":"subscribe","streams":[]})", ErrorCode::out_of_range, "streams");
  expect_error(R"({"op":"subscribe","streams":"state"})", ErrorCode::bad_type, "streams");
  expect_error(R"({"op":"subscribe","streams":["state","video"]})", ErrorCode::bad_value,
               "streams[1]");
  expect_error(R"({"op":"subscribe","streams":["state",3]})", ErrorCode::bad_type, "streams[1]");
  expect_error(R"({"op":"subscribe","streams":["state","state"]})", ErrorCode::bad_request,
               "streams[1]");
  expect_error(R"({"op":"subscribe","streams":["state"],"rate_hz":0})", ErrorCode::out_of_range,
               "rate_hz");
  expect_error(R"({"op":"subscribe","streams":["state"],"rate_hz":1000})", ErrorCode::out_of_range,
               "rate_hz");
  expect_error(R"({"op":"subscribe","streams":["state"],"rate_hz":"30"})", ErrorCode::bad_type,
               "rate_hz");
}

TEST(Protocol, Drive) {
  const auto op = parse_as<DriveOp>(
      R"({"op":"drive","v":0.2,"w":-0.5,"h":0.1,"mode":"rolling","deadman_s":1})");
  EXPECT_DOUBLE_EQ(op.v_m_s, 0.2);
  EXPECT_DOUBLE_EQ(op.w_rad_s, -0.5);
  EXPECT_DOUBLE_EQ(op.h_m.value_or(0), 0.1);
  EXPECT_EQ(op.mode, WheelMode::rolling);
  EXPECT_DOUBLE_EQ(op.deadman_s, 1.0);
  const auto minimal = parse_as<DriveOp>(R"({"op":"drive","v":0,"w":0})");
  EXPECT_FALSE(minimal.h_m);
  EXPECT_FALSE(minimal.mode);
  EXPECT_DOUBLE_EQ(minimal.deadman_s, kDefaultDeadmanS);

  expect_error(R"({"op":"drive","w":0})", ErrorCode::missing_field, "v");
  expect_error(R"({"op":"drive","v":"fast","w":0})", ErrorCode::bad_type, "v");
  expect_error(R"({"op":"drive","v":null,"w":0})", ErrorCode::bad_type, "v");
  expect_error(R"({"op":"drive","v":0,"w":[1]})", ErrorCode::bad_type, "w");
  expect_error(R"({"op":"drive","v":0,"w":0,"mode":"flying"})", ErrorCode::bad_value, "mode");
  expect_error(R"({"op":"drive","v":0,"w":0,"deadman_s":0})", ErrorCode::out_of_range, "deadman_s");
  expect_error(R"({"op":"drive","v":1e300,"w":0})", ErrorCode::out_of_range, "v");
  expect_error(R"({"op":"drive","v":0,"w":0,"speed":1})", ErrorCode::bad_request, "speed");
}

TEST(Protocol, Sim) {
  EXPECT_EQ(parse_as<SimOp>(R"({"op":"sim","action":"pause"})").action.kind, SimActionKind::pause);
  EXPECT_EQ(parse_as<SimOp>(R"({"op":"sim","action":"resume"})").action.kind,
            SimActionKind::resume);
  const auto step = parse_as<SimOp>(R"({"op":"sim","action":"step","steps":25})");
  EXPECT_EQ(step.action.kind, SimActionKind::step);
  EXPECT_EQ(step.action.steps, 25u);
  EXPECT_EQ(parse_as<SimOp>(R"({"op":"sim","action":"step"})").action.steps, 1u);
  EXPECT_EQ(parse_as<SimOp>(R"({"op":"sim","action":"step","steps":3.0})").action.steps, 3u);
  const auto reset =
      parse_as<SimOp>(R"({"op":"sim","action":"reset","seed":18446744073709551615})");
  EXPECT_EQ(reset.action.seed.value_or(0), std::numeric_limits<std::uint64_t>::max());
  EXPECT_FALSE(parse_as<SimOp>(R"({"op":"sim","action":"reset"})").action.seed);
  EXPECT_DOUBLE_EQ(parse_as<SimOp>(R"({"op":"sim","action":"rate","rate":0})").action.rate, 0.0);

  expect_error(R"({"op":"sim"})", ErrorCode::missing_field, "action");
  expect_error(R"({"op":"sim","action":"rewind"})", ErrorCode::bad_value, "action");
  expect_error(R"({"op":"sim","action":"step","steps":0})", ErrorCode::out_of_range, "steps");
  expect_error(R"({"op":"sim","action":"step","steps":2.5})", ErrorCode::out_of_range, "steps");
  expect_error(R"({"op":"sim","action":"step","steps":-1})", ErrorCode::out_of_range, "steps");
  expect_error(R"({"op":"sim","action":"step","steps":1000001})", ErrorCode::out_of_range, "steps");
  expect_error(R"({"op":"sim","action":"pause","steps":2})", ErrorCode::bad_request, "steps");
  expect_error(R"({"op":"sim","action":"rate"})", ErrorCode::missing_field, "rate");
  expect_error(R"({"op":"sim","action":"rate","rate":-1})", ErrorCode::out_of_range, "rate");
  expect_error(R"({"op":"sim","action":"reset","seed":-5})", ErrorCode::out_of_range, "seed");
  expect_error(R"({"op":"sim","action":"reset","seed":"abc"})", ErrorCode::bad_type, "seed");
}

TEST(Protocol, Controller) {
  const auto both =
      parse_as<ControllerOp>(R"({"op":"controller","name":"hopf","params":{"mu":1.5,"k":2}})");
  EXPECT_EQ(both.change.name.value_or(""), "hopf");
  ASSERT_EQ(both.change.params.size(), 2u);
  EXPECT_FALSE(parse_as<ControllerOp>(R"({"op":"controller","params":{"k":1}})").change.name);
  EXPECT_TRUE(parse_as<ControllerOp>(R"({"op":"controller","name":"hopf"})").change.params.empty());

  expect_error(R"({"op":"controller"})", ErrorCode::missing_field, "name");
  expect_error(R"({"op":"controller","name":7})", ErrorCode::bad_type, "name");
  expect_error(R"({"op":"controller","name":""})", ErrorCode::out_of_range, "name");
  expect_error(R"({"op":"controller","params":[1,2]})", ErrorCode::bad_type, "params");
  expect_error(R"({"op":"controller","params":{"k":"big"}})", ErrorCode::bad_type, "params.k");
  expect_error(R"({"op":"controller","params":{"k":null}})", ErrorCode::bad_type, "params.k");
}

TEST(Protocol, Scene) {
  EXPECT_EQ(parse_as<SceneOp>(R"({"op":"scene","name":"uniform-2"})").source.name, "uniform-2");
  const auto inline_scene =
      parse_as<SceneOp>(R"({"op":"scene","scene":{"terrain":{"kind":"flat"}}})");
  EXPECT_TRUE(inline_scene.source.name.empty());
  EXPECT_EQ(Json::parse(inline_scene.source.inline_json)["terrain"]["kind"], "flat");

  expect_error(R"({"op":"scene"})", ErrorCode::missing_field, "name");
  expect_error(R"({"op":"scene","name":"flat","scene":{}})", ErrorCode::bad_request, "name");
  expect_error(R"({"op":"scene","scene":"flat"})", ErrorCode::bad_type, "scene");
  expect_error(R"({"op":"scene","name":["flat"]})", ErrorCode::bad_type, "name");
  // Over the API a scene is a name of the scenes folder, never a path.
  for (const auto* name :
       {"/etc/passwd", "../scenes/flat", "flat.json", "a b", "x/y", ".", "C:\\x"}) {
    expect_error(R"({"op":"scene","name":)" + nlohmann::json(name).dump() + "}",
                 ErrorCode::bad_value, "name");
  }
  expect_error(R"({"op":"scene","name":")" + std::string(65, 'a') + "\"}", ErrorCode::bad_value,
               "name");
  EXPECT_EQ(parse_as<SceneOp>(R"({"op":"scene","name":")" + std::string(64, 'a') + "\"}")
                .source.name.size(),
            64u);
}

TEST(Protocol, Spawn) {
  const auto box = parse_as<SpawnOp>(
      R"({"op":"spawn","kind":"step","p":[1,0,0],"yaw":0.5,"size":[0.2,1,0.15]})");
  EXPECT_EQ(box.spec.kind, ObstacleKind::step);
  EXPECT_DOUBLE_EQ(box.spec.p_world_m[0], 1.0);
  EXPECT_DOUBLE_EQ(box.spec.yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(box.spec.size_m[2], 0.15);
  const auto pipe =
      parse_as<SpawnOp>(R"({"op":"spawn","kind":"pipe","p":[1,0,0.05],"radius":0.05,"length":1})");
  EXPECT_EQ(pipe.spec.kind, ObstacleKind::pipe);
  EXPECT_DOUBLE_EQ(pipe.spec.radius_m, 0.05);
  const auto rock = parse_as<SpawnOp>(
      R"({"op":"spawn","kind":"rock","p":[1,0,0],"size":[0.1,0.1,0.1],"seed":9})");
  EXPECT_EQ(rock.spec.seed, 9u);

  expect_error(R"({"op":"spawn","p":[0,0,0]})", ErrorCode::missing_field, "kind");
  expect_error(R"({"op":"spawn","kind":"tree","p":[0,0,0]})", ErrorCode::bad_value, "kind");
  expect_error(R"({"op":"spawn","kind":"box","size":[1,1,1]})", ErrorCode::missing_field, "p");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0],"size":[1,1,1]})", ErrorCode::bad_type, "p");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,"x",0],"size":[1,1,1]})", ErrorCode::bad_type,
               "p[1]");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,5000],"size":[1,1,1]})",
               ErrorCode::out_of_range, "p[2]");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,0,1]})", ErrorCode::out_of_range,
               "size[1]");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,0]})", ErrorCode::missing_field, "size");
  expect_error(R"({"op":"spawn","kind":"pipe","p":[0,0,0],"radius":0.1})", ErrorCode::missing_field,
               "length");
  expect_error(R"({"op":"spawn","kind":"pipe","p":[0,0,0],"size":[1,1,1]})", ErrorCode::bad_request,
               "size");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,1,1],"radius":1})",
               ErrorCode::bad_request, "radius");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,1,1],"seed":1})",
               ErrorCode::bad_request, "seed");
  expect_error(R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,1,1],"yaw":100})",
               ErrorCode::out_of_range, "yaw");
}

TEST(Protocol, RemoveGetRecord) {
  EXPECT_EQ(parse_as<RemoveOp>(R"({"op":"remove","id":1,"obstacle":"obs3"})").id, "obs3");
  expect_error(R"({"op":"remove"})", ErrorCode::missing_field, "obstacle");
  expect_error(R"({"op":"remove","obstacle":3})", ErrorCode::bad_type, "obstacle");

  for (const auto* what : {"status", "scene", "robot", "controllers", "scenes"}) {
    const auto op = parse_as<GetOp>(std::string(R"({"op":"get","what":")") + what + "\"}");
    EXPECT_EQ(to_string(op.what), what);
  }
  expect_error(R"({"op":"get"})", ErrorCode::missing_field, "what");
  expect_error(R"({"op":"get","what":"secrets"})", ErrorCode::bad_value, "what");

  const auto start = parse_as<RecordOp>(R"({"op":"record","action":"start","file":"run-1.csv"})");
  EXPECT_TRUE(start.request.start);
  EXPECT_EQ(start.request.file, "run-1.csv");
  EXPECT_TRUE(parse_as<RecordOp>(R"({"op":"record","action":"start"})").request.file.empty());
  EXPECT_FALSE(parse_as<RecordOp>(R"({"op":"record","action":"stop"})").request.start);
  for (const auto* file : {"../etc/passwd.csv", "/tmp/x.csv", "a/b.csv", ".hidden.csv", "x.txt",
                           "x y.csv", "run\\1.csv", ".csv"}) {
    expect_error(Json{{"op", "record"}, {"action", "start"}, {"file", file}}.dump(),
                 ErrorCode::bad_value, "file");
  }
  expect_error(R"({"op":"record","action":"stop","file":"a.csv"})", ErrorCode::bad_request, "file");
}

// --- envelopes and bad input --------------------------------------------------------------

TEST(Protocol, IdsAreEchoedAsJson) {
  EXPECT_EQ(parse_request(R"({"op":"get","what":"status","id":42})").id, "42");
  EXPECT_EQ(parse_request(R"({"op":"get","what":"status","id":"a\"b"})").id, R"("a\"b")");
  EXPECT_EQ(parse_request(R"({"op":"get","what":"status","id":null})").id, "");
  EXPECT_EQ(parse_request(R"({"op":"nope","id":7})").id, "7");  // errors keep the id
  expect_error(R"({"op":"get","what":"status","id":{"x":1}})", ErrorCode::bad_type, "id");
  expect_error(R"({"op":"get","what":"status","id":")" + std::string(100, 'x') + "\"}",
               ErrorCode::bad_type, "id");
}

TEST(Protocol, BadEnvelopes) {
  expect_error("", ErrorCode::bad_json, "");
  expect_error("{", ErrorCode::bad_json, "");
  expect_error("{\"op\":\"hello\"} trailing", ErrorCode::bad_json, "");
  expect_error("NaN", ErrorCode::bad_json, "");
  expect_error(R"({"op":"drive","v":NaN,"w":0})", ErrorCode::bad_json, "");
  expect_error(R"({"op":"drive","v":Infinity,"w":0})", ErrorCode::bad_json, "");
  expect_error(R"({"op":"drive","v":1e400,"w":0})", ErrorCode::out_of_range, "");
  expect_error("[1,2,3]", ErrorCode::bad_request, "");
  expect_error("\"hello\"", ErrorCode::bad_request, "");
  expect_error("null", ErrorCode::bad_request, "");
  expect_error("{}", ErrorCode::missing_field, "op");
  expect_error(R"({"op":5})", ErrorCode::bad_type, "op");
  expect_error(R"({"op":null})", ErrorCode::bad_type, "op");
  expect_error(R"({"op":"launch"})", ErrorCode::unknown_op, "op");
  expect_error(R"({"op":"get","what":"status","extra":1})", ErrorCode::bad_request, "extra");
  // Invalid UTF-8 inside a string.
  expect_error("{\"op\":\"get\",\"what\":\"st\xff\xfe\"}", ErrorCode::bad_json, "");
}

TEST(Protocol, DeepNestingIsRefusedWithoutRecursion) {
  const std::string deep =
      "{\"op\":\"scene\",\"scene\":" + std::string(200000, '[') + std::string(200000, ']') + "}";
  expect_error(deep, ErrorCode::bad_json, "");
  // Brackets inside strings do not count.
  const std::string in_string = R"({"op":"hello","name":")" + std::string(60, '[') + "\"}";
  EXPECT_EQ(parse_as<HelloOp>(in_string).name.size(), 60u);
}

TEST(Protocol, OversizedMessagesAreRefused) {
  std::string big = R"({"op":"scene","name":")" + std::string(kMaxMessageBytes, 'x') + "\"}";
  expect_error(big, ErrorCode::too_large, "");
}

// --- checks against the session's view ----------------------------------------------------

TEST(Protocol, DriveLimitsAndResolution) {
  const DriveLimits limits{1.0, 3.0, 0.05, 0.13};
  DriveCommand current;
  current.h_m = 0.11;
  current.mode = WheelMode::rolling;
  DriveOp op;
  op.v_m_s = 0.5;
  op.w_rad_s = -1.0;
  const DriveCommand resolved = resolve_drive(op, current);
  EXPECT_DOUBLE_EQ(resolved.h_m, 0.11);
  EXPECT_EQ(resolved.mode, WheelMode::rolling);
  EXPECT_FALSE(check_drive(resolved, limits));

  auto with = [&](double v, double w, double h) {
    DriveCommand c;
    c.v_m_s = v;
    c.w_rad_s = w;
    c.h_m = h;
    return check_drive(c, limits);
  };
  EXPECT_EQ(with(1.5, 0, 0.1)->field, "v");
  EXPECT_EQ(with(-1.5, 0, 0.1)->field, "v");
  EXPECT_EQ(with(0, 3.5, 0.1)->field, "w");
  EXPECT_EQ(with(0, 0, 0.2)->field, "h");
  EXPECT_EQ(with(0, 0, 0.01)->field, "h");
  EXPECT_EQ(with(std::nan(""), 0, 0.1)->field, "v");
  EXPECT_EQ(with(0, std::numeric_limits<double>::infinity(), 0.1)->field, "w");
  EXPECT_EQ(with(1.5, 0, 0.1)->code, ErrorCode::out_of_range);
  EXPECT_FALSE(with(1.0, -3.0, 0.13));
}

TEST(Protocol, ControllerChangesAreCheckedAgainstTheSchema) {
  ControllerList list;
  list.current = "kuramoto";
  list.available = {{"kuramoto", "", {{"k", "1/s", "", 2.0, 0.0, 10.0}}},
                    {"hopf", "", {{"mu", "1", "", 1.0, 0.1, 5.0}}}};
  ControllerChange change;
  change.params = {{"k", 5.0}};
  EXPECT_FALSE(check_controller_change(change, list));
  change.params = {{"k", 11.0}};
  const auto range = check_controller_change(change, list);
  ASSERT_TRUE(range);
  EXPECT_EQ(range->code, ErrorCode::out_of_range);
  EXPECT_EQ(range->field, "params.k");
  EXPECT_NE(range->message.find("1/s"), std::string::npos);
  // The same text as the sessions' and the plugin host's: core's validate_param.
  EXPECT_EQ(range->message, validate_param(list.available[0].params[0], 11.0).error().message);
  change.params = {{"mu", 1.0}};  // a parameter of hopf, not of the running kuramoto
  EXPECT_EQ(check_controller_change(change, list)->field, "params.mu");
  change.name = "hopf";
  EXPECT_FALSE(check_controller_change(change, list));
  change.name = "vanderpol";
  const auto unknown = check_controller_change(change, list);
  EXPECT_EQ(unknown->code, ErrorCode::unknown_name);
  EXPECT_EQ(unknown->field, "name");
}

// --- server -> client -------------------------------------------------------------------

Snapshot sample_snapshot() {
  Snapshot s;
  s.seq = 123;
  s.state.t_s = 2.46;
  s.state.has_body_pose = true;
  s.state.body_pose.p_world_body_m = {1.5, -0.25, 0.1};
  s.state.body_pose.q_world_body = {0.7071067811865476, 0.0, 0.0, 0.7071067811865476};
  for (std::size_t i = 0; i < kHubCount; ++i) {
    s.state.hubs[i] = {0.1 * static_cast<double>(i), -1.0};
    s.targets.pos_rad[i] = 0.2 * static_cast<double>(i);
    s.targets.vel_rad_s[i] = 3.0;
  }
  s.command = {0.3, -0.2, 0.11, WheelMode::rolling};
  s.controller = "kuramoto";
  s.controller_state_names =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"phi_0", "phi\"1"});
  s.controller_state_values = {0.5, std::numeric_limits<double>::quiet_NaN()};
  s.contacts = {ArcContact{2, 4, {1.0, 2.0, 30.0}, {1.5, 0.0, 0.0}}};
  s.parts = {PartPose{{1, 2, 3}, {1, 0, 0, 0}}, PartPose{{4, 5, 6}, {0, 1, 0, 0}}};
  s.scene_revision = 7;
  s.real_time_factor = 0.9876543;
  return s;
}

TEST(Protocol, StateFrame) {
  const Json frame = Json::parse(encode_state(sample_snapshot()));
  EXPECT_EQ(frame["op"], "state");
  EXPECT_EQ(frame["seq"], 123);
  EXPECT_DOUBLE_EQ(frame["t"].get<double>(), 2.46);
  EXPECT_DOUBLE_EQ(frame["pose"]["p"][0].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(frame["pose"]["p"][1].get<double>(), -0.25);
  EXPECT_NEAR(frame["pose"]["q"][3].get<double>(), 0.7071067811865476, 1e-6);
  ASSERT_EQ(frame["hubs"].size(), kHubCount);
  EXPECT_NEAR(frame["hubs"][3]["pos"].get<double>(), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(frame["hubs"][3]["vel"].get<double>(), -1.0);
  EXPECT_NEAR(frame["targets"]["pos"][7].get<double>(), 1.4, 1e-12);
  EXPECT_EQ(frame["command"]["mode"], "rolling");
  EXPECT_DOUBLE_EQ(frame["command"]["h"].get<double>(), 0.11);
  EXPECT_EQ(frame["deadman"], false);
  ASSERT_EQ(frame["parts"].size(), 2u);
  EXPECT_EQ(frame["parts"][1].size(), 7u);
  EXPECT_DOUBLE_EQ(frame["parts"][1][4].get<double>(), 1.0);
  EXPECT_EQ(frame["scene_rev"], 7);
  EXPECT_NEAR(frame["rtf"].get<double>(), 0.9877, 1e-9);

  Snapshot no_pose = sample_snapshot();
  no_pose.state.has_body_pose = false;
  no_pose.state.hubs[0].pos_rad = std::numeric_limits<double>::infinity();
  const Json frame2 = Json::parse(encode_state(no_pose));
  EXPECT_TRUE(frame2["pose"].is_null());
  EXPECT_TRUE(frame2["hubs"][0]["pos"].is_null());  // JSON has no infinity
}

TEST(Protocol, NumbersHaveSixDecimals) {
  Snapshot s;
  s.state.hubs[0].pos_rad = 123.4567894;
  s.state.hubs[0].vel_rad_s = -2.5;
  s.state.hubs[1].pos_rad = -0.0000004;
  s.state.hubs[1].vel_rad_s = 2.0e10;
  s.state.hubs[2].pos_rad = -1234567.0000005;
  s.state.hubs[2].vel_rad_s = 0.000001;
  const std::string text = encode_state(s);
  EXPECT_NE(text.find(R"({"pos":123.456789,"vel":-2.5})"), std::string::npos) << text;
  EXPECT_NE(text.find(R"({"pos":0,"vel":2e+10})"), std::string::npos) << text;
  EXPECT_NE(text.find(R"({"pos":-1234567.000001,"vel":0.000001})"), std::string::npos) << text;
}

TEST(Protocol, ControllerContactsAndEventFrames) {
  const Snapshot s = sample_snapshot();
  const Json controller = Json::parse(encode_controller_frame(s));
  EXPECT_EQ(controller["op"], "controller");
  EXPECT_EQ(controller["name"], "kuramoto");
  EXPECT_EQ(controller["names"][1], "phi\"1");
  EXPECT_TRUE(controller["values"][1].is_null());

  const Json contacts = Json::parse(encode_contacts_frame(s));
  EXPECT_EQ(contacts["op"], "contacts");
  ASSERT_EQ(contacts["contacts"].size(), 1u);
  EXPECT_EQ(contacts["contacts"][0]["wheel"], 2);
  EXPECT_EQ(contacts["contacts"][0]["arc"], 4);
  EXPECT_DOUBLE_EQ(contacts["contacts"][0]["f"][2].get<double>(), 30.0);

  const SessionEvent event{9, 1.25, EventKind::deadman, "deadman", "loop", "stopped\n"};
  const Json frame = Json::parse(encode_event_frame(event, 3));
  EXPECT_EQ(frame["op"], "event");
  EXPECT_EQ(frame["seq"], 9);
  EXPECT_EQ(frame["kind"], "deadman");
  EXPECT_EQ(frame["code"], "deadman");
  EXPECT_EQ(frame["message"], "stopped\n");
  EXPECT_EQ(frame["missed"], 3);
  EXPECT_FALSE(Json::parse(encode_event_frame(event))["missed"].is_number());
}

TEST(Protocol, Replies) {
  const Json ok = Json::parse(encode_ok("7", "get", R"({"a":1})"));
  EXPECT_EQ(ok["op"], "reply");
  EXPECT_EQ(ok["id"], 7);
  EXPECT_EQ(ok["re"], "get");
  EXPECT_EQ(ok["ok"], true);
  EXPECT_EQ(ok["result"]["a"], 1);
  const Json no_id = Json::parse(encode_ok("", "", ""));
  EXPECT_FALSE(no_id.contains("id"));
  EXPECT_TRUE(no_id["result"].is_object());

  const Json error = Json::parse(
      encode_error("\"x\"", "drive", ProtocolError{ErrorCode::out_of_range, "too fast", "v"}));
  EXPECT_EQ(error["id"], "x");
  EXPECT_EQ(error["ok"], false);
  EXPECT_EQ(error["error"]["code"], "out_of_range");
  EXPECT_EQ(error["error"]["message"], "too fast");
  EXPECT_EQ(error["error"]["field"], "v");
}

TEST(Protocol, ResultBodies) {
  SessionStatus status;
  status.t_s = 1.5;
  status.scene = "flat";
  status.fault = "bad\tthing";
  const Json s = Json::parse(encode_status(status));
  EXPECT_EQ(s["scene"], "flat");
  EXPECT_EQ(s["fault"], "bad\tthing");

  ControllerList list;
  list.current = "k";
  list.values = {{"we\"ird", 1.0}};
  list.available = {{"k", "desc", {{"we\"ird", "1/s", "d", 1.0, 0.0, 2.0}}}};
  const Json c = Json::parse(encode_controllers(list));
  EXPECT_EQ(c["values"]["we\"ird"], 1.0);
  EXPECT_EQ(c["available"][0]["params"][0]["unit"], "1/s");
  EXPECT_EQ(c["available"][0]["params"][0]["max"], 2.0);

  EXPECT_EQ(Json::parse(encode_scenes({"flat", "rocks"}))["scenes"][1], "rocks");
  EXPECT_EQ(Json::parse(encode_record({true, "a.csv", 5}))["rows"], 5);
  EXPECT_EQ(Json::parse(encode_limits({1, 2, 0.05, 0.13}))["h_max"], 0.13);
  const Json drive = Json::parse(encode_drive_result({0.1, 0.2, 0.1, WheelMode::legged}, 0.5));
  EXPECT_EQ(drive["command"]["mode"], "legged");
  EXPECT_EQ(drive["deadman_s"], 0.5);
}

TEST(Protocol, JsonStringsAreEscapedAndUtf8Repaired) {
  static constexpr char kText[] = "a\"b\\c\n\x01\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80";
  const std::string text(kText, sizeof kText - 1);
  std::string out;
  append_json_string(out, text);
  EXPECT_EQ(Json::parse(out).get<std::string>(), text);
  for (const std::string& bad :
       {std::string("\xff"), std::string("\xc3"), std::string("\xed\xa0\x80"),
        std::string("\xc0\xaf"), std::string("\xf4\x90\x80\x80")}) {
    std::string repaired;
    append_json_string(repaired, "x" + bad + "y");
    EXPECT_TRUE(Json::accept(repaired)) << repaired;
    EXPECT_NE(repaired.find("\xEF\xBF\xBD"), std::string::npos);
  }
}

}  // namespace
}  // namespace wheg::net
