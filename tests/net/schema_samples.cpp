// Prints real protocol traffic, one JSON object per line, for check_schemas.py to hold against
// net/schema/: {"schema": "client/message" | "server/...", "valid": bool, "message": ...}.
// Client messages come with the parser's verdict, so the schemas and the parser must agree;
// replies and frames come from the real encoders and dispatcher (over the fake session).

#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <wheg/net/dispatcher.hpp>
#include <wheg/net/protocol.hpp>

#include "fake_session.hpp"

namespace {

using namespace wheg;
using namespace wheg::net;

void emit(const char* schema, bool valid, const std::string& message) {
  std::printf("{\"schema\":\"%s\",\"valid\":%s,\"message\":%s}\n", schema, valid ? "true" : "false",
              message.c_str());
}

// Requests in the order a session would see them (the first takes control).
const std::vector<std::string> kRequests = {
    R"({"op":"hello","id":1,"protocol":1,"control":true,"name":"web"})",
    R"({"op":"hello","id":"x"})",
    R"({"op":"subscribe","id":2,"streams":["state","events"],"rate_hz":30})",
    R"({"op":"unsubscribe","id":3,"streams":["state"]})",
    R"({"op":"unsubscribe"})",
    R"({"op":"drive","id":4,"v":0.25,"w":-0.3,"h":0.1,"mode":"legged","deadman_s":0.5})",
    R"({"op":"drive","v":0,"w":0})",
    R"({"op":"sim","id":5,"action":"step","steps":10})",
    R"({"op":"sim","action":"rate","rate":0})",
    R"({"op":"sim","action":"reset","seed":42})",
    R"({"op":"sim","action":"reset"})",
    R"({"op":"sim","action":"pause"})",
    R"({"op":"sim","action":"resume"})",
    R"({"op":"controller","id":6,"name":"hopf","params":{"mu":1.5}})",
    R"({"op":"controller","params":{"mu":2}})",
    R"({"op":"scene","id":7,"name":"uniform-1"})",
    R"({"op":"scene","id":8,"scene":{"terrain":{"kind":"flat"}}})",
    R"({"op":"spawn","id":9,"kind":"pipe","p":[1,0,0.05],"radius":0.05,"length":1})",
    R"({"op":"spawn","kind":"rock","p":[1,0,0],"size":[0.1,0.1,0.1],"seed":3})",
    R"({"op":"spawn","kind":"step","p":[1,0,0],"yaw":0.3,"size":[0.3,1,0.15]})",
    R"({"op":"remove","id":10,"obstacle":"obs1"})",
    R"({"op":"get","id":11,"what":"status"})",
    R"({"op":"get","what":"scene"})",
    R"({"op":"get","what":"robot"})",
    R"({"op":"get","what":"controllers"})",
    R"({"op":"get","what":"scenes"})",
    R"({"op":"record","id":12,"action":"start","file":"climb-1.csv"})",
    R"({"op":"record","action":"stop"})",
    // Refused by the parser, and by the schemas.
    R"({"id":1})",
    R"({"op":"launch"})",
    R"({"op":"hello","protocol":2})",
    R"({"op":"hello","control":"yes"})",
    R"({"op":"subscribe","streams":[]})",
    R"({"op":"subscribe","streams":["state","state"]})",
    R"({"op":"subscribe","streams":["video"]})",
    R"({"op":"subscribe","streams":["state"],"rate_hz":0})",
    R"({"op":"drive","w":0})",
    R"({"op":"drive","v":"fast","w":0})",
    R"({"op":"drive","v":null,"w":0})",
    R"({"op":"drive","v":0,"w":0,"mode":"flying"})",
    R"({"op":"drive","v":0,"w":0,"deadman_s":9})",
    R"({"op":"drive","v":0,"w":0,"speed":1})",
    R"({"op":"sim","action":"rewind"})",
    R"({"op":"sim","action":"pause","steps":2})",
    R"({"op":"sim","action":"rate"})",
    R"({"op":"sim","action":"step","steps":0})",
    R"({"op":"sim","action":"step","steps":2.5})",
    R"({"op":"sim","action":"reset","seed":-1})",
    R"({"op":"controller"})",
    R"({"op":"controller","params":{"k":"big"}})",
    R"({"op":"scene"})",
    R"({"op":"scene","name":"flat","scene":{}})",
    R"({"op":"spawn","kind":"box","p":[0,0,0]})",
    R"({"op":"spawn","kind":"box","p":[0,0],"size":[1,1,1]})",
    R"({"op":"spawn","kind":"pipe","p":[0,0,0],"size":[1,1,1],"radius":1,"length":1})",
    R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,1,1],"seed":1})",
    R"({"op":"spawn","kind":"box","p":[0,0,0],"size":[1,0,1]})",
    R"({"op":"remove","obstacle":3})",
    R"({"op":"get","what":"secrets"})",
    R"({"op":"record","action":"start","file":"../x.csv"})",
    R"({"op":"record","action":"stop","file":"x.csv"})",
};

Snapshot sample_snapshot(bool with_pose) {
  Snapshot s;
  s.seq = 617;
  s.state.t_s = 12.34;
  s.state.has_body_pose = with_pose;
  s.state.body_pose.p_world_body_m = {1.52, -0.03, 0.101};
  s.state.body_pose.q_world_body = {0.9998, 0.0, 0.0, 0.0175};
  for (std::size_t i = 0; i < kHubCount; ++i) s.state.hubs[i] = {18.2, 2.5};
  s.state.hubs[3].vel_rad_s = std::numeric_limits<double>::quiet_NaN();
  s.controller = "kuramoto";
  s.controller_state_names =
      std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"phi_0", "r"});
  s.controller_state_values = {0.12, std::numeric_limits<double>::infinity()};
  s.contacts = {ArcContact{0, 2, {0.4, 0.01, 9.7}, {1.61, 0.22, 0.0}}};
  s.parts.assign(3, PartPose{{1.52, -0.03, 0.101}, {1, 0, 0, 0}});
  s.real_time_factor = 0.9991;
  return s;
}

}  // namespace

int main() {
  testing::FakeSessionOptions options;
  options.run_loop = false;
  testing::FakeSession session(options);
  Dispatcher dispatcher(session, {});
  Subscriptions subs;
  for (const auto& text : kRequests) {
    const Parsed parsed = parse_request(text);
    emit("client/message", parsed.ok(), text);
    const std::string reply = dispatcher.handle(1, parsed, &subs, std::chrono::steady_clock::now());
    emit("server/reply", true, reply);
  }
  dispatcher.disconnected(1, std::chrono::steady_clock::now());

  for (const bool with_pose : {true, false}) {
    const Snapshot s = sample_snapshot(with_pose);
    emit("server/state", true, encode_state(s));
    emit("server/controller", true, encode_controller_frame(s));
    emit("server/contacts", true, encode_contacts_frame(s));
  }
  session.tick_once();
  emit("server/state", true, encode_state(*session.latest()));
  for (const auto& event : session.events_after(0, 100).events) {
    emit("server/event", true, encode_event_frame(event));
  }
  emit("server/event", true,
       encode_event_frame(SessionEvent{3, 1.0, EventKind::fault, "fault", "x", "y"}, 2));
  emit("server/reply", true,
       encode_error("", "", ProtocolError{ErrorCode::too_large, "limit", "message"}));
  return 0;
}
