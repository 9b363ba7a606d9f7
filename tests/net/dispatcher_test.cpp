// Each op against a session (the fake one, ticked by hand), control arbitration and the
// token, without sockets.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include <wheg/net/dispatcher.hpp>

#include "fake_session.hpp"

namespace wheg::net {
namespace {

using Json = nlohmann::json;
using testing::FakeSession;
using testing::FakeSessionOptions;

FakeSessionOptions manual() {
  FakeSessionOptions options;
  options.run_loop = false;
  return options;
}

class DispatcherTest : public ::testing::Test {
 protected:
  explicit DispatcherTest(std::string token = {}) : dispatcher_(session_, std::move(token)) {}

  Json call(std::uint64_t client, const Json& message) {
    const Parsed parsed = parse_request(message.dump());
    return Json::parse(dispatcher_.handle(client, parsed, &subs_[client % 4], now()));
  }
  static SteadyTime now() { return std::chrono::steady_clock::now(); }

  static void expect_error(const Json& reply, const std::string& code,
                           const std::string& field = "") {
    EXPECT_EQ(reply["ok"], false) << reply;
    EXPECT_EQ(reply["error"]["code"], code) << reply;
    if (!field.empty()) {
      EXPECT_EQ(reply["error"]["field"], field) << reply;
    }
  }
  static void expect_ok(const Json& reply) { EXPECT_EQ(reply["ok"], true) << reply; }

  std::vector<SessionEvent> events() { return session_.events_after(0, 100).events; }

  FakeSession session_{manual()};
  Dispatcher dispatcher_;
  Subscriptions subs_[4];
};

TEST_F(DispatcherTest, HelloDescribesTheServer) {
  const Json reply = call(1, {{"op", "hello"}, {"id", 5}, {"name", "web"}});
  expect_ok(reply);
  EXPECT_EQ(reply["id"], 5);
  EXPECT_EQ(reply["re"], "hello");
  const Json& r = reply["result"];
  EXPECT_EQ(r["protocol"], 1);
  EXPECT_EQ(r["client"], 1);
  EXPECT_EQ(r["control"], false);
  EXPECT_TRUE(r["holder"].is_null());
  EXPECT_EQ(r["token_required"], false);
  EXPECT_EQ(r["ops"].size(), 11u);
  EXPECT_EQ(r["streams"].size(), 4u);
  EXPECT_EQ(r["limits"]["max_message_bytes"], kMaxMessageBytes);
  EXPECT_EQ(r["drive"]["v_max"], 1.0);
  EXPECT_EQ(r["period_s"], 0.02);
}

TEST_F(DispatcherTest, ControlIsHeldByOneClientAtATime) {
  expect_error(call(1, {{"op", "drive"}, {"v", 0.1}, {"w", 0}}), "not_in_control", "op");
  const Json take = call(1, {{"op", "hello"}, {"control", true}, {"name", "alice"}});
  expect_ok(take);
  EXPECT_EQ(take["result"]["control"], true);
  EXPECT_EQ(take["result"]["holder"], 1);
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));  // again: still ok

  const Json refused = call(2, {{"op", "hello"}, {"control", true}});
  expect_error(refused, "control_held", "control");
  EXPECT_NE(refused["error"]["message"].get<std::string>().find("alice"), std::string::npos);
  expect_error(call(2, {{"op", "drive"}, {"v", 0.1}, {"w", 0}}), "not_in_control");
  expect_error(call(2, {{"op", "sim"}, {"action", "pause"}}), "not_in_control");
  // Watching needs no control.
  expect_ok(call(2, {{"op", "get"}, {"what", "status"}}));
  expect_ok(call(2, {{"op", "subscribe"}, {"streams", {"state"}}}));

  // Giving it back: hello with control false.
  const Json release = call(1, {{"op", "hello"}, {"control", false}});
  EXPECT_EQ(release["result"]["control"], false);
  EXPECT_FALSE(dispatcher_.control_holder());
  expect_ok(call(2, {{"op", "hello"}, {"control", true}}));
  EXPECT_EQ(dispatcher_.control_holder().value_or(0), 2u);

  int control_events = 0;
  for (const auto& e : events()) control_events += e.kind == EventKind::control;
  EXPECT_EQ(control_events, 3);  // alice took, alice released, client 2 took
}

TEST_F(DispatcherTest, LeavingReleasesControlAndStopsTheRobot) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  expect_ok(call(1, {{"op", "drive"}, {"v", 0.5}, {"w", 0.2}}));
  session_.tick_once();
  EXPECT_DOUBLE_EQ(session_.latest()->command.v_m_s, 0.5);
  dispatcher_.disconnected(1, now());
  EXPECT_FALSE(dispatcher_.control_holder());
  session_.tick_once();
  EXPECT_DOUBLE_EQ(session_.latest()->command.v_m_s, 0.0);
  EXPECT_DOUBLE_EQ(session_.latest()->command.w_rad_s, 0.0);
  const auto log = events();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().kind, EventKind::control);
  EXPECT_NE(log.back().message.find("left"), std::string::npos);
  dispatcher_.disconnected(7, now());  // unknown clients are fine
}

TEST_F(DispatcherTest, DriveIsCheckedAndCarriesHeightAndMode) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  const Json first = call(1, {{"op", "drive"},
                              {"v", 0.2},
                              {"w", 0.1},
                              {"h", 0.12},
                              {"mode", "rolling"},
                              {"deadman_s", 1.0}});
  expect_ok(first);
  EXPECT_EQ(first["result"]["command"]["h"], 0.12);
  EXPECT_EQ(first["result"]["deadman_s"], 1.0);
  // No h or mode: the last ones carry over, even before the loop has applied them.
  const Json second = call(1, {{"op", "drive"}, {"v", 0.3}, {"w", 0}});
  EXPECT_EQ(second["result"]["command"]["h"], 0.12);
  EXPECT_EQ(second["result"]["command"]["mode"], "rolling");

  expect_error(call(1, {{"op", "drive"}, {"v", 1.5}, {"w", 0}}), "out_of_range", "v");
  expect_error(call(1, {{"op", "drive"}, {"v", 0}, {"w", -4}}), "out_of_range", "w");
  expect_error(call(1, {{"op", "drive"}, {"v", 0}, {"w", 0}, {"h", 0.5}}), "out_of_range", "h");

  const auto drives = session_.drives();
  ASSERT_EQ(drives.size(), 2u);
  EXPECT_DOUBLE_EQ(drives[1].command.v_m_s, 0.3);
  EXPECT_DOUBLE_EQ(drives[0].deadman_s, 1.0);
}

TEST_F(DispatcherTest, SimActions) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  EXPECT_EQ(call(1, {{"op", "sim"}, {"action", "pause"}})["result"]["paused"], true);
  const Json step = call(1, {{"op", "sim"}, {"action", "step"}, {"steps", 3}});
  EXPECT_EQ(step["result"]["seq"], 3);
  EXPECT_EQ(call(1, {{"op", "sim"}, {"action", "rate"}, {"rate", 0}})["result"]["rate"], 0);
  EXPECT_EQ(call(1, {{"op", "sim"}, {"action", "reset"}, {"seed", 4}})["result"]["t"], 0.0);
  EXPECT_EQ(call(1, {{"op", "sim"}, {"action", "resume"}})["result"]["paused"], false);
}

TEST_F(DispatcherTest, ControllerSwitchAndParameters) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  const Json set = call(1, {{"op", "controller"}, {"params", {{"k_phase", 4.0}}}});
  expect_ok(set);
  EXPECT_EQ(set["result"]["values"]["k_phase"], 4.0);
  expect_error(call(1, {{"op", "controller"}, {"params", {{"k_phase", 40.0}}}}), "out_of_range",
               "params.k_phase");
  expect_error(call(1, {{"op", "controller"}, {"params", {{"nope", 1.0}}}}), "unknown_name",
               "params.nope");
  expect_error(call(1, {{"op", "controller"}, {"name", "vanderpol"}}), "unknown_name", "name");
  const Json change = call(1, {{"op", "controller"}, {"name", "hopf"}, {"params", {{"mu", 2.0}}}});
  expect_ok(change);
  EXPECT_EQ(change["result"]["current"], "hopf");
  EXPECT_EQ(change["result"]["values"]["mu"], 2.0);
}

TEST_F(DispatcherTest, ScenesAndObstacles) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  EXPECT_EQ(call(1, {{"op", "scene"}, {"name", "uniform-1"}})["result"]["scene"], "uniform-1");
  const Json missing = call(1, {{"op", "scene"}, {"name", "moon"}});
  expect_error(missing, "rejected", "name");
  EXPECT_NE(missing["error"]["message"].get<std::string>().find("moon"), std::string::npos);
  expect_ok(call(1, {{"op", "scene"}, {"scene", {{"terrain", {{"kind", "flat"}}}}}}));
  EXPECT_EQ(Json::parse(session_.last_inline_scene())["terrain"]["kind"], "flat");

  const Json spawn = call(
      1,
      {{"op", "spawn"}, {"kind", "pipe"}, {"p", {1, 0, 0.05}}, {"radius", 0.05}, {"length", 1.0}});
  expect_ok(spawn);
  const std::string id = spawn["result"]["obstacle"];
  const Json scene = call(1, {{"op", "get"}, {"what", "scene"}});
  ASSERT_EQ(scene["result"]["obstacles"].size(), 1u);
  EXPECT_EQ(scene["result"]["obstacles"][0]["kind"], "pipe");
  EXPECT_EQ(scene["result"]["parts"].size(), 49u);
  expect_ok(call(1, {{"op", "remove"}, {"obstacle", id}}));
  expect_error(call(1, {{"op", "remove"}, {"obstacle", id}}), "rejected", "id");
}

TEST_F(DispatcherTest, GetEverything) {
  EXPECT_EQ(call(1, {{"op", "get"}, {"what", "status"}})["result"]["robot"], "fake");
  EXPECT_EQ(call(1, {{"op", "get"}, {"what", "robot"}})["result"]["name"], "fake");
  EXPECT_EQ(call(1, {{"op", "get"}, {"what", "scenes"}})["result"]["scenes"].size(), 3u);
  const Json controllers = call(1, {{"op", "get"}, {"what", "controllers"}});
  EXPECT_EQ(controllers["result"]["current"], "kuramoto");
  EXPECT_EQ(controllers["result"]["available"].size(), 3u);
  EXPECT_EQ(controllers["result"]["available"][0]["params"][0]["unit"], "1/s");
}

TEST_F(DispatcherTest, Recording) {
  expect_ok(call(1, {{"op", "hello"}, {"control", true}}));
  const Json start = call(1, {{"op", "record"}, {"action", "start"}, {"file", "a.csv"}});
  EXPECT_EQ(start["result"]["recording"], true);
  EXPECT_EQ(start["result"]["file"], "a.csv");
  expect_error(call(1, {{"op", "record"}, {"action", "start"}}), "rejected");
  session_.tick_once();
  const Json stop = call(1, {{"op", "record"}, {"action", "stop"}});
  EXPECT_EQ(stop["result"]["recording"], false);
  EXPECT_EQ(stop["result"]["rows"], 1);
}

TEST_F(DispatcherTest, SubscriptionsChangeTheClientState) {
  const Json sub =
      call(1, {{"op", "subscribe"}, {"streams", {"state", "events"}}, {"rate_hz", 10}});
  EXPECT_EQ(sub["result"]["subscribed"]["state"], 10.0);
  EXPECT_TRUE(subs_[1].has(Stream::events));
  call(1, {{"op", "subscribe"}, {"streams", {"contacts"}}});
  EXPECT_DOUBLE_EQ(subs_[1].rate_hz[static_cast<std::size_t>(Stream::contacts)], kDefaultRateHz);
  call(1, {{"op", "unsubscribe"}, {"streams", {"state"}}});
  EXPECT_FALSE(subs_[1].has(Stream::state));
  EXPECT_TRUE(subs_[1].has(Stream::events));
  const Json none = call(1, {{"op", "unsubscribe"}});
  EXPECT_TRUE(none["result"]["subscribed"].empty());
}

TEST_F(DispatcherTest, ParseErrorsAndThrowingSessionsBecomeReplies) {
  const Parsed bad = parse_request(R"({"op":"drive","id":"q","v":"x","w":0})");
  const Json reply = Json::parse(dispatcher_.handle(1, bad, nullptr, now()));
  expect_error(reply, "bad_type", "v");
  EXPECT_EQ(reply["id"], "q");
  session_.throw_on_status(true);
  expect_error(call(1, {{"op", "get"}, {"what", "status"}}), "internal");
}

TEST_F(DispatcherTest, NeedsWorker) {
  const auto worker = [](const char* text) {
    return Dispatcher::needs_worker(*parse_request(text).request);
  };
  EXPECT_FALSE(worker(R"({"op":"drive","v":0,"w":0})"));
  EXPECT_FALSE(worker(R"({"op":"hello"})"));
  EXPECT_FALSE(worker(R"({"op":"subscribe","streams":["state"]})"));
  EXPECT_FALSE(worker(R"({"op":"get","what":"status"})"));
  EXPECT_TRUE(worker(R"({"op":"get","what":"scene"})"));
  EXPECT_TRUE(worker(R"({"op":"scene","name":"flat"})"));
  EXPECT_TRUE(worker(R"({"op":"sim","action":"pause"})"));
  EXPECT_TRUE(worker(R"({"op":"record","action":"stop"})"));
}

class TokenDispatcherTest : public DispatcherTest {
 protected:
  TokenDispatcherTest() : DispatcherTest("s3cret") {}
};

TEST_F(TokenDispatcherTest, ControlNeedsTheToken) {
  EXPECT_EQ(call(1, {{"op", "hello"}})["result"]["token_required"], true);
  expect_error(call(1, {{"op", "hello"}, {"control", true}}), "unauthorized", "token");
  expect_error(call(1, {{"op", "hello"}, {"control", true}, {"token", "s3cre"}}), "unauthorized",
               "token");
  expect_error(call(1, {{"op", "hello"}, {"control", true}, {"token", "s3cret!"}}), "unauthorized",
               "token");
  expect_ok(call(1, {{"op", "hello"}, {"control", true}, {"token", "s3cret"}}));
  expect_ok(call(2, {{"op", "subscribe"}, {"streams", {"state"}}}));  // watching is free
}

}  // namespace
}  // namespace wheg::net
