// The server end to end: real Beast websocket and HTTP clients against a running Server on
// 127.0.0.1 (ephemeral port), backed by the fake session's loop at 50 Hz.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <wheg/net/protocol.hpp>
#include <wheg/net/server.hpp>

#include "fake_session.hpp"
#include "ws_client.hpp"

namespace wheg::net {
namespace {

namespace fs = std::filesystem;
using testing::ConnectOptions;
using testing::FakeSession;
using testing::FakeSessionOptions;
using testing::HandshakeResult;
using testing::Json;
using testing::WsClient;
using namespace std::chrono_literals;

bool is_op(const Json& m, const char* op) {
  return m.is_object() && m.value("op", "") == op;
}

// A plain TCP connection (POSIX sockets) for the connection-limit tests: any local address,
// bytes as given, and whether the server closed it.
class RawConnection {
 public:
  RawConnection(const std::string& address, std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    ::inet_pton(AF_INET, address.c_str(), &to.sin_addr);
    connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) == 0;
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool send(const std::string& text) {
    return connected_ &&
           ::send(fd_, text.data(), text.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(text.size());
  }
  // What arrives within `timeout` (until the first read that ends a pause); "" when closed.
  std::optional<std::string> receive(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char chunk[4096];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    return n <= 0 ? std::string() : std::string(chunk, static_cast<std::size_t>(n));
  }
  // True when the server closes the connection within `timeout`.
  bool closed_within(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      const auto got = receive(std::max(left, 1ms));
      if (got && got->empty()) return true;
    }
    return false;
  }
  bool connected() const { return connected_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

// This machine's first non-loopback IPv4 address, if it has one.
std::optional<std::string> lan_address() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return std::nullopt;
  std::optional<std::string> found;
  for (const ifaddrs* a = list; a != nullptr && !found; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if ((ntohl(in->sin_addr.s_addr) >> 24) == 127) continue;
    char text[INET_ADDRSTRLEN];
    ::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
    found = text;
  }
  ::freeifaddrs(list);
  return found;
}

const std::string kGet = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(std::random_device{}());
    base_ = fs::temp_directory_path() / ("wheg-server-" + std::to_string(rng()));
    fs::create_directories(base_ / "web" / "js");
    std::ofstream(base_ / "web" / "index.html") << "<!doctype html><title>wheg</title>";
    std::ofstream(base_ / "web" / "js" / "app.js") << "export const x = 1;";
    std::ofstream(base_ / "secret.txt") << "outside";
  }
  void TearDown() override {
    server_.reset();
    session_.reset();
    fs::remove_all(base_);
  }

  void start(ServerConfig config = {}, FakeSessionOptions options = {}) {
    session_ = std::make_unique<FakeSession>(options);
    // bind_address: ServerConfig's default, 127.0.0.1, unless a test binds elsewhere.
    config.port = 0;
    config.web_root = base_ / "web";
    server_ = std::make_unique<Server>(*session_, std::move(config));
    const auto port = server_->start();
    ASSERT_TRUE(port.ok()) << port.error().describe();
    port_ = *port;
    ASSERT_NE(port_, 0);
  }

  std::unique_ptr<WsClient> client(const ConnectOptions& options = {}) {
    HandshakeResult result;
    auto c = WsClient::connect(port_, options, &result);
    EXPECT_TRUE(c) << result.error << " (HTTP " << result.http_status << ")";
    return c;
  }

  std::unique_ptr<WsClient> controller() {
    auto c = client();
    if (!c) return c;
    const Json reply = c->request({{"op", "hello"}, {"control", true}});
    EXPECT_EQ(reply["ok"], true) << reply;
    return c;
  }

  static void expect_error(const Json& reply, const std::string& code, const std::string& field) {
    ASSERT_TRUE(reply.is_object()) << "no reply";
    EXPECT_EQ(reply["ok"], false) << reply;
    EXPECT_EQ(reply["error"]["code"], code) << reply;
    EXPECT_EQ(reply["error"]["field"], field) << reply;
  }

  fs::path base_;
  std::unique_ptr<FakeSession> session_;
  std::unique_ptr<Server> server_;
  std::uint16_t port_ = 0;
};

TEST_F(ServerTest, EveryOpOverAWebsocket) {
  start();
  auto c = client();
  ASSERT_TRUE(c);
  const Json hello = c->request({{"op", "hello"}, {"id", "h"}, {"control", true}, {"name", "t"}});
  EXPECT_EQ(hello["id"], "h");
  EXPECT_EQ(hello["result"]["control"], true);
  EXPECT_EQ(hello["result"]["protocol"], 1);

  const Json sub = c->request({{"op", "subscribe"},
                               {"streams", {"state", "controller", "contacts", "events"}},
                               {"rate_hz", 20}});
  EXPECT_EQ(sub["ok"], true) << sub;
  const auto state = c->wait_for([](const Json& m) { return is_op(m, "state"); }, 2s);
  ASSERT_TRUE(state);
  EXPECT_EQ(state->message["hubs"].size(), 8u);
  EXPECT_EQ(state->message["parts"].size(), 49u);
  EXPECT_TRUE(state->message["pose"]["q"].is_array());
  EXPECT_TRUE(c->wait_for([](const Json& m) { return is_op(m, "controller"); }, 2s));
  EXPECT_TRUE(c->wait_for([](const Json& m) { return is_op(m, "contacts"); }, 2s));

  EXPECT_EQ(c->request({{"op", "drive"}, {"v", 0.2}, {"w", 0.1}, {"h", 0.1}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "sim"}, {"action", "pause"}})["result"]["paused"], true);
  EXPECT_EQ(c->request({{"op", "sim"}, {"action", "step"}, {"steps", 2}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "sim"}, {"action", "rate"}, {"rate", 2}})["result"]["rate"], 2);
  EXPECT_EQ(c->request({{"op", "sim"}, {"action", "reset"}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "sim"}, {"action", "resume"}})["result"]["paused"], false);
  EXPECT_EQ(c->request({{"op", "controller"}, {"name", "hopf"}})["result"]["current"], "hopf");
  EXPECT_EQ(c->request({{"op", "controller"}, {"params", {{"mu", 2}}}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "scene"}, {"name", "step-15cm"}})["result"]["scene"], "step-15cm");
  const Json spawn =
      c->request({{"op", "spawn"}, {"kind", "box"}, {"p", {1, 0, 0}}, {"size", {0.2, 0.2, 0.1}}});
  ASSERT_EQ(spawn["ok"], true) << spawn;
  EXPECT_EQ(c->request({{"op", "remove"}, {"obstacle", spawn["result"]["obstacle"]}})["ok"], true);
  for (const auto* what : {"status", "scene", "robot", "controllers", "scenes"}) {
    const Json got = c->request({{"op", "get"}, {"what", what}});
    EXPECT_EQ(got["ok"], true) << what << ": " << got;
    EXPECT_EQ(got["re"], "get");
  }
  EXPECT_EQ(c->request({{"op", "record"}, {"action", "start"}, {"file", "x.csv"}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "record"}, {"action", "stop"}})["ok"], true);
  // The scene load published an event.
  EXPECT_TRUE(
      c->wait_for([](const Json& m) { return is_op(m, "event") && m["kind"] == "scene"; }, 2s));
  EXPECT_EQ(c->request({{"op", "unsubscribe"}})["result"]["subscribed"].size(), 0u);
}

TEST_F(ServerTest, BadInputGetsErrorRepliesAndTheConnectionGoesOn) {
  start();
  auto c = controller();
  ASSERT_TRUE(c);
  const auto ticks_before = session_->ticks();
  const auto next_reply = [&] {
    const auto r = c->wait_for([](const Json& m) { return is_op(m, "reply"); }, 3s);
    return r ? r->message : Json();
  };
  struct Case {
    std::string text;
    const char* code;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"{not json", "bad_json", ""},
      {"[1,2]", "bad_request", ""},
      {R"({"op":"teleport"})", "unknown_op", "op"},
      {R"({"op":"drive","v":"fast","w":0})", "bad_type", "v"},
      {R"({"op":"drive","v":null,"w":0})", "bad_type", "v"},
      {R"({"op":"drive","v":1e400,"w":0})", "out_of_range", ""},
      {R"({"op":"drive","v":1e300,"w":0})", "out_of_range", "v"},
      {R"({"op":"drive","v":5,"w":0})", "out_of_range", "v"},
      {R"({"op":"drive","v":0,"w":0,"h":1})", "out_of_range", "h"},
      {R"({"op":"subscribe","streams":["state"],"rate_hz":5000})", "out_of_range", "rate_hz"},
      {R"({"op":"sim","action":"step","steps":-3})", "out_of_range", "steps"},
      {"{\"op\":\"get\",\"what\":\"" + std::string(1000, 'x') + "\"}", "out_of_range", "what"},
  };
  for (const auto& test : cases) {
    c->send_text(test.text);
    expect_error(next_reply(), test.code, test.field);
  }
  // A message over 1 MiB, and a binary frame.
  c->send_text(R"({"op":"scene","name":")" + std::string(kMaxMessageBytes + 10, 'x') + "\"}");
  expect_error(next_reply(), "too_large", "message");
  c->send_binary(std::string("\x01\x02\x03", 3));
  expect_error(next_reply(), "binary_frame", "");

  // Still connected, still in control, and the loop kept ticking.
  EXPECT_EQ(c->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}})["ok"], true);
  EXPECT_EQ(c->request({{"op", "get"}, {"what", "status"}})["ok"], true);
  EXPECT_GT(session_->ticks(), ticks_before);
  EXPECT_FALSE(c->closed());
}

TEST_F(ServerTest, HandshakeNeedsTheSubprotocolAndThePath) {
  start();
  ConnectOptions none;
  none.subprotocol = "";
  EXPECT_FALSE(WsClient::connect(port_, none));
  EXPECT_EQ(testing::upgrade_status(port_, "/ws", ""), 400);
  EXPECT_EQ(testing::upgrade_status(port_, "/ws", "foxglove.websocket.v1"), 400);
  EXPECT_EQ(testing::upgrade_status(port_, "/socket", "wheg.v1"), 404);
  EXPECT_EQ(testing::upgrade_status(port_, "/ws", "wheg.v1"), 101);
  ConnectOptions list;
  list.subprotocol = "x.v2, wheg.v1";
  HandshakeResult result;
  EXPECT_TRUE(WsClient::connect(port_, list, &result)) << result.error;
}

TEST_F(ServerTest, ControlHandOver) {
  start();
  auto a = client();
  auto b = client();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->request({{"op", "subscribe"}, {"streams", {"events"}}})["ok"], true);
  EXPECT_EQ(a->request({{"op", "hello"}, {"control", true}, {"name", "alice"}})["ok"], true);
  expect_error(b->request({{"op", "hello"}, {"control", true}}), "control_held", "control");
  expect_error(b->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}}), "not_in_control", "op");
  EXPECT_TRUE(b->wait_for(
      [](const Json& m) {
        return is_op(m, "event") && m["kind"] == "control" &&
               m["message"].get<std::string>() == "client 1 (alice) took control";
      },
      2s));

  EXPECT_EQ(a->request({{"op", "drive"}, {"v", 0.4}, {"w", 0}})["ok"], true);
  a.reset();  // alice leaves: control is free and the robot stops at once
  EXPECT_TRUE(b->wait_for(
      [](const Json& m) {
        return is_op(m, "event") && m["kind"] == "control" &&
               m["message"].get<std::string>().find("released") != std::string::npos;
      },
      2s));
  DriveCommand stopped;
  stopped.v_m_s = 0.0;
  EXPECT_TRUE(session_->wait_applied(stopped, 1s));
  const Json take = b->request({{"op", "hello"}, {"control", true}});
  EXPECT_EQ(take["result"]["control"], true) << take;
  EXPECT_EQ(b->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}})["ok"], true);
}

// Finding 8: with a token, no websocket (so neither control nor watching) and no recording
// without it; the page itself is free, so that it can ask for the token.
TEST_F(ServerTest, TokenGuardsTheWebsocketAndTheRecordings) {
  ServerConfig config;
  config.token = "let me/in";
  config.data_root = base_ / "data";
  start(config);
  fs::create_directories(base_ / "data");
  std::ofstream(base_ / "data" / "run-1.csv") << "t,x\n0,0.1\n";

  const auto bare = testing::upgrade_request(port_, {});
  EXPECT_EQ(bare.status, 401);
  EXPECT_NE(bare.body.find("needs a token"), std::string::npos) << bare.body;
  EXPECT_EQ(testing::upgrade_status(port_, "/ws", "wheg.v1"), 401);
  ConnectOptions none;
  EXPECT_FALSE(WsClient::connect(port_, none));
  EXPECT_EQ(testing::upgrade_request(port_, {{"Authorization", "Bearer let me/in"}}).status, 101);

  // A browser's way: the query (percent-encoded); control then needs nothing more.
  ConnectOptions query;
  query.target = "/ws?token=let%20me%2Fin";
  auto c = client(query);
  ASSERT_TRUE(c);
  const Json hello = c->request({{"op", "hello"}, {"control", true}});
  EXPECT_EQ(hello["ok"], true) << hello;
  EXPECT_EQ(hello["result"]["token_required"], true);
  EXPECT_EQ(c->request({{"op", "subscribe"}, {"streams", {"state"}}})["ok"], true);

  for (const char* target : {"/data/", "/data/run-1.csv", "/ws"}) {
    EXPECT_EQ(testing::http_request(port_, "GET", target).status, 401) << target;
    EXPECT_EQ(testing::http_request(port_, "HEAD", target).status, 401) << target;
  }
  EXPECT_EQ(testing::http_request(port_, "GET", "/data/run-1.csv?token=let+me%2Fin").status, 200);
  EXPECT_EQ(
      testing::http_request(port_, "GET", "/data/", {}, {{"Authorization", "Bearer let me/in"}})
          .status,
      200);
  // A plain GET of /ws tells a page whether its token is right.
  EXPECT_EQ(testing::http_request(port_, "GET", "/ws?token=let%20me%2Fin").status, 426);
  EXPECT_EQ(testing::http_request(port_, "GET", "/").status, 200);
  EXPECT_EQ(testing::http_request(port_, "GET", "/js/app.js").status, 200);
}

TEST_F(ServerTest, WrongTokensAreSlowedDownThenTheConnectionIsClosed) {
  ServerConfig config;
  config.token = "letmein";
  config.data_root = base_ / "data";
  config.token_failure_delay = 100ms;
  auto lines = std::make_shared<std::vector<std::string>>();
  auto mutex = std::make_shared<std::mutex>();
  config.log = [lines, mutex](std::string_view line) {
    const std::lock_guard lock(*mutex);
    lines->emplace_back(line);
  };
  start(config);
  const std::vector<std::string> guesses(6, "/data/?token=letmeout");
  const auto answers = testing::keep_alive_gets(port_, guesses);
  // Three answers, each later than the one before (100, 200, 400 ms), then the server closed.
  ASSERT_EQ(answers.size(), 3u);
  for (std::size_t i = 0; i < answers.size(); ++i) {
    EXPECT_EQ(answers[i].result.status, 401);
    EXPECT_EQ(answers[i].result.body, "wrong token\n");
    EXPECT_GE(answers[i].took, 100ms * (1 << i)) << i;
  }
  // The websocket upgrade counts the same way.
  const auto upgrades =
      testing::keep_alive_gets(port_, std::vector<std::string>(5, "/ws?token=nope"),
                               {{"Upgrade", "websocket"},
                                {"Connection", "Upgrade"},
                                {"Sec-WebSocket-Version", "13"},
                                {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="},
                                {"Sec-WebSocket-Protocol", "wheg.v1"}});
  EXPECT_EQ(upgrades.size(), 3u);
  {
    const std::lock_guard lock(*mutex);
    const auto logged = std::count_if(lines->begin(), lines->end(), [](const std::string& l) {
      return l.find("wrong token from 127.0.0.1:") == 0;
    });
    EXPECT_EQ(logged, 6) << ::testing::PrintToString(*lines);
  }
  // The right token on a fresh connection is answered at once.
  const auto right = testing::keep_alive_gets(port_, {"/data/?token=letmein"});
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(right[0].result.status, 200);
  EXPECT_LT(right[0].took, 100ms);
  // A missing token is no guess: answered at once, and not counted.
  const auto missing = testing::keep_alive_gets(port_, std::vector<std::string>(4, "/data/"));
  ASSERT_EQ(missing.size(), 4u);
  for (const auto& m : missing) {
    EXPECT_EQ(m.result.status, 401);
    EXPECT_LT(m.took, 100ms);
  }
}

// Finding 7: sockets that trickle a request head are cut at the header timeout (not the
// 30 s HTTP timeout), so that they free their slots and the operator gets in.
TEST_F(ServerTest, TricklingRequestHeadsAreCutAtTheHeaderTimeout) {
  ServerConfig config;
  config.max_connections = 8;
  config.header_timeout = 300ms;
  start(config);
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < 8; ++i) {
    slow.push_back(std::make_unique<RawConnection>("127.0.0.1", port_));
    ASSERT_TRUE(slow.back()->send("GET / HTTP/1.1\r\n"));
  }
  std::this_thread::sleep_for(50ms);
  const auto start_time = std::chrono::steady_clock::now();
  // A header line every 50 ms does not extend the deadline.
  std::size_t cut = 0;
  while (cut < slow.size() && std::chrono::steady_clock::now() - start_time < 3s) {
    cut = 0;
    for (auto& c : slow) cut += c->send("X-Slow: 1\r\n") ? 0 : 1;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(cut, slow.size());
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, 2s);
  EXPECT_TRUE(client());
}

// Finding 7: sockets trickling request heads hold every TCP slot; the operator's next
// connection (whose head comes at once) takes the slot of the one that waited longest.
TEST_F(ServerTest, TricklingSocketsGiveTheirSlotsToTheOperatorsNextConnection) {
  ServerConfig config;
  config.max_connections = 8;
  start(config);
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < 8; ++i) {
    slow.push_back(std::make_unique<RawConnection>("127.0.0.1", port_));
    ASSERT_TRUE(slow.back()->send("GET / HTTP/1.1\r\n"));
  }
  std::this_thread::sleep_for(50ms);
  auto operator_client = controller();
  ASSERT_TRUE(operator_client);
  std::this_thread::sleep_for(200ms);
  int cut = 0;
  for (auto& c : slow) cut += c->closed_within(20ms) ? 1 : 0;
  EXPECT_EQ(cut, 1) << "one trickling socket gives its slot up, the others wait on";
  EXPECT_EQ(operator_client->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}})["ok"], true);
}

// Finding 7: with the token on, websockets without it are refused at the upgrade, so idle
// unauthenticated websockets cannot fill the client slots and lock the operator out.
TEST_F(ServerTest, WebsocketsWithoutTheTokenHoldNoClientSlot) {
  ServerConfig config;
  config.token = "letmein";
  config.max_clients = 4;
  start(config);
  std::vector<std::unique_ptr<WsClient>> refused;
  for (int i = 0; i < 16; ++i) {
    refused.push_back(WsClient::connect(port_));
    EXPECT_FALSE(refused.back()) << i;
    EXPECT_EQ(testing::upgrade_request(port_, {}).status, 401) << i;
  }
  ConnectOptions with_token;
  with_token.target = "/ws?token=letmein";
  auto operator_client = client(with_token);
  ASSERT_TRUE(operator_client);
  EXPECT_EQ(operator_client->request({{"op", "hello"}, {"control", true}})["ok"], true);
}

// Finding 7: clients with the token filling every watcher slot cannot lock the operator
// out: the reserve admits it, and once it holds control it takes the oldest watcher's slot;
// a client in the reserve that does not take control is closed after the grace period.
TEST_F(ServerTest, TheReserveSlotLetsTheOperatorInWhenWatchersFillEverySlot) {
  ServerConfig config;
  config.token = "letmein";
  config.max_clients = 4;
  config.reserve_clients = 1;
  config.reserve_grace = 500ms;
  start(config);
  ConnectOptions with_token;
  with_token.target = "/ws?token=letmein";
  std::vector<std::unique_ptr<WsClient>> watchers;
  for (int i = 0; i < 4; ++i) {
    watchers.push_back(client(with_token));
    ASSERT_TRUE(watchers.back()) << i;
    EXPECT_EQ(watchers.back()->request({{"op", "get"}, {"what", "status"}})["ok"], true);
  }

  auto operator_client = client(with_token);  // into the reserve
  ASSERT_TRUE(operator_client);
  EXPECT_EQ(operator_client->request({{"op", "hello"}, {"control", true}})["ok"], true);
  // The oldest watcher gives its slot up (1013: try again later); the others stay.
  ASSERT_TRUE(watchers.front()->wait_closed(2s));
  EXPECT_EQ(watchers.front()->close_code(), 1013);
  for (std::size_t i = 1; i < watchers.size(); ++i) EXPECT_FALSE(watchers[i]->closed()) << i;

  // The reserve is free again; a non-holder in it is closed after the grace period (1008),
  // and while it is there nobody else gets in.
  HandshakeResult result;
  auto intruder = WsClient::connect(port_, with_token, &result);
  ASSERT_TRUE(intruder) << result.error << " (HTTP " << result.http_status << ")";
  expect_error(intruder->request({{"op", "hello"}, {"control", true}}), "control_held", "control");
  EXPECT_EQ(testing::upgrade_request(port_, {{"Authorization", "Bearer letmein"}}).status, 503);
  const auto admitted = std::chrono::steady_clock::now();
  ASSERT_TRUE(intruder->wait_closed(3s));
  EXPECT_EQ(intruder->close_code(), 1008);
  EXPECT_GE(std::chrono::steady_clock::now() - admitted, 300ms);
  for (std::size_t i = 1; i < watchers.size(); ++i) EXPECT_FALSE(watchers[i]->closed()) << i;

  EXPECT_EQ(operator_client->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}})["ok"], true);
  auto next = WsClient::connect(port_, with_token);  // the reserve is free once more
  EXPECT_TRUE(next);
}

// Finding 7: one non-loopback address holds at most max_connections_per_address
// connections; loopback (every local user, the operator's browser) is exempt.
TEST_F(ServerTest, ANonLoopbackAddressHasAConnectionLimit) {
  const auto lan = lan_address();
  if (!lan) GTEST_SKIP() << "no non-loopback IPv4 address on this machine";
  ServerConfig config;
  config.bind_address = "0.0.0.0";
  config.max_connections_per_address = 4;
  start(config);
  std::vector<std::unique_ptr<RawConnection>> from_lan;
  for (int i = 0; i < 4; ++i) {
    from_lan.push_back(std::make_unique<RawConnection>(*lan, port_));
    ASSERT_TRUE(from_lan.back()->send(kGet));
    const auto answer = from_lan.back()->receive(2s);
    ASSERT_TRUE(answer && answer->starts_with("HTTP/1.1 200")) << i;
  }
  RawConnection fifth(*lan, port_);
  ASSERT_TRUE(fifth.connected());
  EXPECT_TRUE(fifth.closed_within(1s)) << "the fifth from " << *lan;
  std::vector<std::unique_ptr<RawConnection>> local;
  for (int i = 0; i < 10; ++i) {
    local.push_back(std::make_unique<RawConnection>("127.0.0.1", port_));
    ASSERT_TRUE(local.back()->send(kGet));
    const auto answer = local.back()->receive(2s);
    EXPECT_TRUE(answer && answer->starts_with("HTTP/1.1 200")) << "loopback " << i;
  }
  from_lan.pop_back();  // one slot free again
  std::this_thread::sleep_for(100ms);
  RawConnection again(*lan, port_);
  ASSERT_TRUE(again.send(kGet));
  const auto answer = again.receive(2s);
  EXPECT_TRUE(answer && answer->starts_with("HTTP/1.1 200"));
}

// Cross-site websocket hijacking: a page of another site may open a websocket to the server
// from the user's browser; its Origin says so.
TEST_F(ServerTest, WebsocketsFromOtherOriginsAreRefused) {
  ServerConfig config;
  config.allowed_origins = {"https://Console.Example.org"};
  start(config);
  const std::string own = "http://127.0.0.1:" + std::to_string(port_);
  const auto with_origin = [&](const std::string& origin) {
    return testing::upgrade_request(port_, {{"Origin", origin}});
  };
  for (const std::string& origin :
       {std::string("http://evil.example"), std::string("null"), std::string("http://127.0.0.1:1"),
        std::string("https://127.0.0.1:") + std::to_string(port_),
        std::string("http://localhost:") + std::to_string(port_), std::string("file://")}) {
    const auto r = with_origin(origin);
    EXPECT_EQ(r.status, 403) << origin;
    EXPECT_NE(r.body.find("origin"), std::string::npos) << origin << ": " << r.body;
  }
  EXPECT_EQ(with_origin(own).status, 101);
  EXPECT_EQ(with_origin("HTTP://127.0.0.1:" + std::to_string(port_)).status, 101);
  EXPECT_EQ(with_origin("https://console.example.org").status, 101);
  EXPECT_EQ(with_origin("https://console.example.org:443").status, 101);
  // No Origin: a program, not a page.
  EXPECT_EQ(testing::upgrade_request(port_, {}).status, 101);
  // Reached as localhost, the page's origin is http://localhost:<port>.
  const std::string localhost = "localhost:" + std::to_string(port_);
  EXPECT_EQ(
      testing::upgrade_request(port_, {{"Host", localhost}, {"Origin", "http://" + localhost}})
          .status,
      101);

  // A real client from the page's own origin talks; one from elsewhere never gets a socket.
  ConnectOptions page;
  page.headers = {{"Origin", own}};
  auto c = client(page);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->request({{"op", "hello"}, {"control", true}})["ok"], true);
  ConnectOptions hostile;
  hostile.headers = {{"Origin", "http://evil.example"}};
  const auto before = server_->stats().clients_total;
  EXPECT_FALSE(WsClient::connect(port_, hostile));
  EXPECT_EQ(server_->stats().clients_total, before);
}

// DNS rebinding: a name the attacker controls, resolving to 127.0.0.1, makes the browser
// treat the server as the attacker's own origin; the Host header still names it.
TEST_F(ServerTest, OnlyLocalAndAllowedHostsAreServed) {
  ServerConfig config;
  config.data_root = base_ / "data";
  config.allowed_hosts = {"Robot.Lan"};
  start(config);
  const std::string port = std::to_string(port_);
  for (const std::string& host :
       {std::string("evil.example"), "evil.example:" + port, std::string("127.0.0.1.evil.example"),
        std::string("localhost.evil.example:") + port, std::string("[::2]:") + port,
        std::string("10.0.0.1"), std::string("local host")}) {
    for (const char* target : {"/", "/js/app.js", "/data/"}) {
      const auto r = testing::http_request(port_, "GET", target, "", {{"Host", host}});
      EXPECT_EQ(r.status, 403) << host << " " << target;
      EXPECT_NE(r.body.find("ost"), std::string::npos) << host << ": " << r.body;
    }
    const auto ws = testing::upgrade_request(port_, {{"Host", host}});
    EXPECT_EQ(ws.status, 403) << host;
    ConnectOptions options;
    options.host = host;
    EXPECT_FALSE(WsClient::connect(port_, options)) << host;
  }
  EXPECT_EQ(testing::http_request(port_, "GET", "/", "", {{"Host", ""}}).status, 403);
  for (const std::string& host :
       {std::string("localhost"), "localhost:" + port, "LOCALHOST:" + port, "127.0.0.1:" + port,
        std::string("127.1.2.3"), "[::1]:" + port, std::string("[::1]"), std::string("robot.lan"),
        "robot.lan:" + port}) {
    EXPECT_EQ(testing::http_request(port_, "GET", "/", "", {{"Host", host}}).status, 200) << host;
    EXPECT_EQ(testing::http_request(port_, "GET", "/data/", "", {{"Host", host}}).status, 200)
        << host;
    ConnectOptions options;
    options.host = host;
    HandshakeResult result;
    EXPECT_TRUE(WsClient::connect(port_, options, &result)) << host << ": " << result.error;
  }
}

TEST_F(ServerTest, BadAllowListsAreRefusedAtStart) {
  FakeSession session(FakeSessionOptions{});
  ServerConfig hosts;
  hosts.port = 0;
  hosts.allowed_hosts = {"evil.example/path"};
  const auto a = Server(session, hosts).start();
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().field, "allowed_hosts");
  ServerConfig origins;
  origins.port = 0;
  origins.allowed_origins = {"null"};
  const auto b = Server(session, origins).start();
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().field, "allowed_origins");
}

// A holder that goes quiet loses control: the robot stops and another client may take it.
TEST_F(ServerTest, ControlLeaseExpiresWhenTheHolderGoesQuiet) {
  ServerConfig config;
  config.control_lease = 600ms;
  start(config);
  auto a = client();
  auto b = client();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->request({{"op", "subscribe"}, {"streams", {"events"}}})["ok"], true);
  const Json hello = a->request({{"op", "hello"}, {"control", true}, {"name", "alice"}});
  EXPECT_EQ(hello["result"]["limits"]["lease_s"], 0.6) << hello;
  // Messages, any kind, renew it.
  for (int i = 0; i < 6; ++i) {
    std::this_thread::sleep_for(200ms);
    const Json reply = i % 2 == 0
                           ? a->request({{"op", "drive"}, {"v", 0.3}, {"w", 0}, {"deadman_s", 2}})
                           : a->request({{"op", "get"}, {"what", "status"}});
    EXPECT_EQ(reply["ok"], true) << reply;
  }
  const auto quiet = std::chrono::steady_clock::now();
  expect_error(b->request({{"op", "hello"}, {"control", true}}), "control_held", "control");
  DriveCommand moving;
  moving.v_m_s = 0.3;
  EXPECT_TRUE(session_->wait_applied(moving, 1s));
  const auto released = b->wait_for(
      [](const Json& m) {
        return is_op(m, "event") && m["kind"] == "control" && m["code"] == "control_released";
      },
      3s);
  ASSERT_TRUE(released);
  const double after_s = std::chrono::duration<double>(released->at - quiet).count();
  EXPECT_GT(after_s, 0.5);
  EXPECT_LT(after_s, 1.5);
  EXPECT_NE(released->message["message"].get<std::string>().find("alice"), std::string::npos);
  DriveCommand stopped;
  stopped.v_m_s = 0.0;
  EXPECT_TRUE(session_->wait_applied(stopped, 1s));
  expect_error(a->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}}), "not_in_control", "op");
  EXPECT_EQ(b->request({{"op", "hello"}, {"control", true}})["result"]["control"], true);
}

TEST_F(ServerTest, DeadmanStopsTheRobot) {
  start();
  auto c = controller();
  ASSERT_TRUE(c);
  EXPECT_EQ(
      c->request({{"op", "subscribe"}, {"streams", {"state", "events"}}, {"rate_hz", 50}})["ok"],
      true);
  const auto sent = std::chrono::steady_clock::now();
  EXPECT_EQ(c->request({{"op", "drive"}, {"v", 0.3}, {"w", 0}, {"deadman_s", 0.2}})["ok"], true);
  EXPECT_TRUE(
      c->wait_for([](const Json& m) { return is_op(m, "state") && m["command"]["v"] == 0.3; }, 1s));
  const auto stopped =
      c->wait_for([](const Json& m) { return is_op(m, "state") && m["deadman"] == true; }, 2s);
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->message["command"]["v"], 0.0);
  const double after_s = std::chrono::duration<double>(stopped->at - sent).count();
  EXPECT_GE(after_s, 0.2);
  EXPECT_LT(after_s, 0.6);
  EXPECT_TRUE(
      c->wait_for([](const Json& m) { return is_op(m, "event") && m["kind"] == "deadman"; }, 1s));
  // Driving again re-arms it.
  EXPECT_EQ(c->request({{"op", "drive"}, {"v", 0.2}, {"w", 0}})["ok"], true);
  EXPECT_TRUE(
      c->wait_for([](const Json& m) { return is_op(m, "state") && m["command"]["v"] == 0.2; }, 1s));
}

TEST_F(ServerTest, TelemetryRateFollowsTheSubscription) {
  start();
  auto c = client();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->request({{"op", "subscribe"}, {"streams", {"state"}}, {"rate_hz", 10}})["ok"], true);
  c->take_all();
  std::this_thread::sleep_for(1s);
  int states = 0;
  for (const auto& r : c->take_all()) states += is_op(r.message, "state");
  EXPECT_GE(states, 8);
  EXPECT_LE(states, 12);
  // Faster than the loop: one frame per tick (50 Hz), never the same tick twice.
  EXPECT_EQ(c->request({{"op", "subscribe"}, {"streams", {"state"}}, {"rate_hz", 100}})["ok"],
            true);
  c->take_all();
  std::this_thread::sleep_for(1s);
  std::vector<std::uint64_t> seqs;
  for (const auto& r : c->take_all()) {
    if (is_op(r.message, "state")) seqs.push_back(r.message["seq"]);
  }
  EXPECT_GE(seqs.size(), 40u);
  EXPECT_LE(seqs.size(), 56u);
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_GT(seqs[i], seqs[i - 1]);
}

TEST_F(ServerTest, SlowOpsDoNotBlockDriving) {
  FakeSessionOptions options;
  options.slow_op_delay = 600ms;
  start({}, options);
  auto c = controller();
  ASSERT_TRUE(c);
  c->send_json({{"op", "scene"}, {"id", "slow"}, {"name", "flat"}});
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(c->request({{"op", "drive"}, {"v", 0.1}, {"w", 0}})["ok"], true);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 300ms);
  const auto slow = c->wait_for([](const Json& m) { return m.value("id", "") == "slow"; }, 3s);
  ASSERT_TRUE(slow);
  EXPECT_EQ(slow->message["ok"], true);
}

TEST_F(ServerTest, StaticFiles) {
  start();
  const auto index = testing::http_request(port_, "GET", "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_NE(index.body.find("wheg"), std::string::npos);
  const auto js = testing::http_request(port_, "GET", "/js/app.js?v=1");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  const auto head = testing::http_request(port_, "HEAD", "/js/app.js");
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.content_length, std::string("export const x = 1;").size());
  EXPECT_TRUE(head.body.empty());
  EXPECT_EQ(testing::http_request(port_, "GET", "/missing.css").status, 404);
  for (const auto* target :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/js/..%2f..%2fsecret.txt", "/..%5csecret.txt"}) {
    const auto r = testing::http_request(port_, "GET", target);
    EXPECT_EQ(r.status, 403) << target;
    EXPECT_EQ(r.body.find("outside"), std::string::npos);
  }
  EXPECT_EQ(testing::http_request(port_, "POST", "/", "x=1").status, 405);
  EXPECT_EQ(testing::http_request(port_, "GET", "/%zz").status, 400);
}

// Finding 10: past a limit the client gets an answer naming it (and then the connection
// ends), not a reset; before, the exchange never completed (ok false, status 0).
TEST_F(ServerTest, OversizedRequestsAreAnsweredWithTheirLimit) {
  start();
  struct Case {
    const char* what;
    std::string method;
    std::string target;
    std::string body;
    testing::Headers headers;
    int status;
    const char* limit;
  };
  testing::Headers many;
  for (int i = 0; i < 40; ++i)
    many.emplace_back("X-Field-" + std::to_string(i), std::string(500, 'f'));
  const std::vector<Case> cases = {
      {"a 10 KiB URL", "GET", "/" + std::string(10 * 1024, 'u'), "", {}, 414, "8192"},
      {"a 40 KiB URL", "GET", "/?q=" + std::string(40 * 1024, 'u'), "", {}, 414, "8192"},
      {"a 20 KiB header", "GET", "/", "", {{"X-Pad", std::string(20 * 1024, 'p')}}, 431, "16384"},
      {"40 headers of 500 bytes", "GET", "/", "", many, 431, "16384"},
      {"a 100 KiB body", "POST", "/", std::string(100 * 1024, 'b'), {}, 413, "65536"},
      {"a 2 MiB body", "POST", "/data/x.csv", std::string(2 << 20, 'b'), {}, 413, "65536"},
  };
  for (const auto& test : cases) {
    const auto r = testing::http_request(port_, test.method, test.target, test.body, test.headers);
    EXPECT_TRUE(r.ok) << test.what << ": no answer";
    EXPECT_EQ(r.status, test.status) << test.what;
    EXPECT_NE(r.body.find(test.limit), std::string::npos) << test.what << ": " << r.body;
  }
  // Just under the limits is served; and the server goes on.
  EXPECT_EQ(testing::http_request(port_, "GET", "/?q=" + std::string(8000, 'u')).status, 200);
  EXPECT_EQ(
      testing::http_request(port_, "GET", "/", "", {{"X-Pad", std::string(15000, 'p')}}).status,
      200);
  EXPECT_EQ(testing::http_request(port_, "POST", "/", std::string(60 * 1024, 'b')).status, 405);
  auto c = client();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->request({{"op", "get"}, {"what", "status"}})["ok"], true);
}

// Finding 10: a folder (or file) link out of the web root is a 403, as docs/api.md says,
// whether or not something is behind it; links within the root are served.
TEST_F(ServerTest, SymlinksOutOfTheWebRootAreForbidden) {
  fs::create_directories(base_ / "outside" / "sub");
  std::ofstream(base_ / "outside" / "page.html") << "outside";
  fs::create_directory_symlink(base_ / "outside", base_ / "web" / "out");
  fs::create_symlink(base_ / "nothing.txt", base_ / "web" / "dangling.txt");
  fs::create_directory_symlink(base_ / "web" / "js", base_ / "web" / "scripts");
  start();
  for (const auto* target :
       {"/out", "/out/", "/out/page.html", "/out/missing.html", "/out/sub/", "/dangling.txt"}) {
    const auto r = testing::http_request(port_, "GET", target);
    EXPECT_EQ(r.status, 403) << target;
    EXPECT_NE(r.body.find("outside the web root"), std::string::npos) << target << ": " << r.body;
  }
  const auto inside = testing::http_request(port_, "GET", "/scripts/app.js");
  EXPECT_EQ(inside.status, 200);
  EXPECT_EQ(inside.body, "export const x = 1;");
  EXPECT_EQ(testing::http_request(port_, "GET", "/scripts/missing.js").status, 404);
}

// Finding 9: watchers flooding slow requests as fast as they can get "busy" themselves, but
// every request of the control holder is answered, promptly; before, the holder's were
// refused "busy" or waited behind the watchers'.
TEST_F(ServerTest, WatchersFloodingSlowRequestsNeverDelayTheHolder) {
  FakeSessionOptions options;
  options.scene_json_delay = 20ms;  // each get scene holds a worker this long
  start({}, options);
  auto holder = controller();
  ASSERT_TRUE(holder);
  constexpr int kWatchers = 4;
  std::vector<std::unique_ptr<WsClient>> watchers;
  for (int i = 0; i < kWatchers; ++i) {
    watchers.push_back(client());
    ASSERT_TRUE(watchers.back());
  }
  std::atomic<bool> flooding{true};
  std::vector<std::thread> floods;
  for (auto& watcher : watchers) {
    floods.emplace_back([&flooding, w = watcher.get()] {
      std::size_t sent = 0;
      while (flooding) {
        // As fast as the server answers: never more than 100 requests in flight.
        if (sent > w->received_total() + 100) {
          std::this_thread::sleep_for(1ms);
          continue;
        }
        w->send_json({{"op", "get"}, {"what", "scene"}, {"id", std::to_string(sent++)}});
      }
    });
  }
  std::this_thread::sleep_for(300ms);  // the watchers' lane is full by now
  using Clock = std::chrono::steady_clock;
  Clock::duration slowest{};
  for (int i = 0; i < 30; ++i) {
    const Json request = i % 3 == 0
                             ? Json{{"op", "sim"}, {"action", i % 2 == 0 ? "pause" : "resume"}}
                         : i % 3 == 1 ? Json{{"op", "controller"}, {"name", "hopf"}}
                                      : Json{{"op", "get"}, {"what", "controllers"}};
    const auto t0 = Clock::now();
    const Json reply = holder->request(request);
    slowest = std::max(slowest, Clock::now() - t0);
    EXPECT_EQ(reply["ok"], true) << i << ": " << reply;
  }
  flooding = false;
  for (auto& t : floods) t.join();
  const double slowest_ms = std::chrono::duration<double, std::milli>(slowest).count();
  RecordProperty("holder_slowest_reply_ms", std::to_string(slowest_ms));
  // A get scene takes 20 ms; waiting behind the watchers' 64 would take over a second.
  EXPECT_LT(slowest_ms, 250.0);
  int busy = 0;
  int answered = 0;
  for (auto& watcher : watchers) {
    for (const auto& r : watcher->take_all()) {
      if (!is_op(r.message, "reply")) continue;
      if (r.message["ok"] == true) ++answered;
      if (r.message["ok"] == false && r.message["error"]["code"] == "busy") ++busy;
    }
  }
  EXPECT_GT(busy, 0);      // the flood did fill the watchers' lane
  EXPECT_GT(answered, 0);  // and was served as far as it goes
}

TEST_F(ServerTest, RecordingsAreDownloadsFromTheDataFolderOnly) {
  ServerConfig config;
  config.data_root = base_ / "data";
  start(config);
  // Before the first recording the folder may not exist: an empty listing, clear 404s.
  const auto empty = testing::http_request(port_, "GET", "/data/");
  EXPECT_EQ(empty.status, 200);
  EXPECT_EQ(empty.content_type, "application/json");
  EXPECT_EQ(Json::parse(empty.body), Json::parse(R"({"files":[]})"));
  const auto missing = testing::http_request(port_, "GET", "/data/run-1.csv");
  EXPECT_EQ(missing.status, 404);
  EXPECT_NE(missing.body.find("no recording named 'run-1.csv'"), std::string::npos) << missing.body;

  fs::create_directories(base_ / "data");
  const std::string csv = "t,x\n0,0.1\n0.02,0.2\n";
  std::ofstream(base_ / "data" / "run-1.csv") << csv;
  std::ofstream(base_ / "data" / "notes.txt") << "not a recording";
  const auto got = testing::http_request(port_, "GET", "/data/run-1.csv");
  EXPECT_EQ(got.status, 200);
  EXPECT_EQ(got.content_type, "text/csv; charset=utf-8");
  EXPECT_EQ(got.content_disposition, "attachment; filename=\"run-1.csv\"");
  EXPECT_EQ(got.body, csv);
  const auto head = testing::http_request(port_, "HEAD", "/data/run-1.csv");
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.content_length, csv.size());
  EXPECT_TRUE(head.body.empty());
  const auto listed = testing::http_request(port_, "GET", "/data");
  const auto list = Json::parse(listed.body);
  const auto head_list = testing::http_request(port_, "HEAD", "/data/");
  EXPECT_EQ(head_list.status, 200);
  EXPECT_EQ(head_list.content_length, listed.body.size());
  EXPECT_TRUE(head_list.body.empty());
  ASSERT_EQ(list["files"].size(), 1u) << list;
  EXPECT_EQ(list["files"][0]["name"], "run-1.csv");
  EXPECT_EQ(list["files"][0]["bytes"], csv.size());
  EXPECT_EQ(list["files"][0]["url"], "/data/run-1.csv");

  EXPECT_EQ(testing::http_request(port_, "GET", "/data/notes.txt").status, 404);
  for (const auto* target :
       {"/data/../secret.txt", "/data/%2e%2e/secret.txt", "/data/..%2fsecret.txt",
        "/data/..%5csecret.txt", "/data/../web/index.html"}) {
    const auto r = testing::http_request(port_, "GET", target);
    EXPECT_EQ(r.status, 403) << target;
    EXPECT_EQ(r.body.find("outside"), std::string::npos) << target;
  }
  EXPECT_EQ(testing::http_request(port_, "POST", "/data/run-1.csv", "x").status, 405);

  // The record replies name the download.
  auto c = controller();
  ASSERT_TRUE(c);
  const Json start_reply =
      c->request({{"op", "record"}, {"action", "start"}, {"file", "run-2.csv"}});
  EXPECT_EQ(start_reply["result"]["url"], "/data/run-2.csv") << start_reply;
  const Json stop_reply = c->request({{"op", "record"}, {"action", "stop"}});
  EXPECT_EQ(stop_reply["result"]["url"], "/data/run-2.csv") << stop_reply;
  EXPECT_EQ(stop_reply["result"]["file"], "run-2.csv") << stop_reply;
}

TEST_F(ServerTest, WithoutADataFolderRecordingsAreNotServed) {
  start();
  std::ofstream(base_ / "web" / "x.csv") << "t\n";
  const auto r = testing::http_request(port_, "GET", "/data/x.csv");
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(r.body.find("no data folder"), std::string::npos) << r.body;
  EXPECT_EQ(testing::http_request(port_, "GET", "/x.csv").status, 200);
  auto c = controller();
  ASSERT_TRUE(c);
  const Json reply = c->request({{"op", "record"}, {"action", "start"}, {"file", "y.csv"}});
  EXPECT_EQ(reply["ok"], true) << reply;
  EXPECT_FALSE(reply["result"].contains("url")) << reply;
}

TEST_F(ServerTest, SlowClientIsDroppedWithoutSlowingOthers) {
  ServerConfig config;
  config.socket_send_buffer_bytes = 8 * 1024;
  config.write_stall_timeout = 500ms;
  FakeSessionOptions options;
  options.parts = 400;  // about 40 kB per state frame: buffers fill fast
  start(config, options);

  ConnectOptions small;
  small.receive_buffer_bytes = 8 * 1024;
  auto slow = client(small);
  auto good = client();
  ASSERT_TRUE(slow && good);
  EXPECT_EQ(slow->request({{"op", "subscribe"}, {"streams", {"state"}}, {"rate_hz", 100}})["ok"],
            true);
  EXPECT_EQ(good->request({{"op", "subscribe"}, {"streams", {"state"}}, {"rate_hz", 20}})["ok"],
            true);
  slow->pause_reading();
  good->take_all();
  const auto ticks0 = session_->ticks();
  const auto t0 = std::chrono::steady_clock::now();

  // The stalled client goes within about a second; the other one keeps its rate.
  const auto deadline = t0 + 5s;
  while (server_->stats().slow_disconnects == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(server_->stats().slow_disconnects, 1u);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
  std::this_thread::sleep_for(1s);
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int frames = 0;
  for (const auto& r : good->take_all()) frames += is_op(r.message, "state");
  EXPECT_GT(frames, 0.8 * 20 * elapsed_s) << frames << " frames in " << elapsed_s << " s";
  // The loop never waited for the network.
  const double tick_rate = static_cast<double>(session_->ticks() - ticks0) / elapsed_s;
  EXPECT_GT(tick_rate, 45.0);
  slow->resume_reading();
  EXPECT_TRUE(slow->wait_closed(3s));
  EXPECT_EQ(server_->stats().clients, 1u);
  EXPECT_GT(server_->stats().telemetry_dropped, 0u);
}

TEST_F(ServerTest, FiftyClientsComeAndGoAtRandom) {
  ServerConfig config;
  config.io_threads = 2;
  start(config);
  const auto ticks0 = session_->ticks();
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<int> failures{0};
  std::atomic<int> sessions{0};
  std::vector<std::thread> threads;
  for (int worker = 0; worker < 50; ++worker) {
    threads.emplace_back([&, worker] {
      std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(worker));
      std::uniform_int_distribution<int> pick(0, 9);
      const auto end = t0 + 5s;
      while (std::chrono::steady_clock::now() < end) {
        auto c = WsClient::connect(port_);
        if (!c) {
          ++failures;
          continue;
        }
        ++sessions;
        const int steps = 1 + pick(rng);
        for (int i = 0; i < steps; ++i) {
          Json reply;
          switch (pick(rng) % 4) {
            case 0:
              reply = c->request({{"op", "subscribe"},
                                  {"streams", {"state", "events"}},
                                  {"rate_hz", 5 + pick(rng) * 5}});
              break;
            case 1:
              reply = c->request({{"op", "get"}, {"what", "status"}});
              break;
            case 2:
              reply = c->request({{"op", "unsubscribe"}});
              break;
            default:
              reply = c->request({{"op", "hello"}, {"name", "w"}});
              break;
          }
          if (reply["ok"] != true) ++failures;
          std::this_thread::sleep_for(std::chrono::milliseconds(pick(rng) * 20));
        }
        if (pick(rng) < 3) {
          c->abort();  // some leave without a close handshake
        } else {
          c->close(1s);
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GT(sessions.load(), 100);
  const double tick_rate = static_cast<double>(session_->ticks() - ticks0) / elapsed_s;
  EXPECT_GT(tick_rate, 45.0);
  EXPECT_LT(tick_rate, 55.0);
  // Everyone is gone, and a newcomer is served as the first one was.
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (server_->stats().clients > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(server_->stats().clients, 0u);
  auto last = client();
  ASSERT_TRUE(last);
  EXPECT_EQ(last->request({{"op", "get"}, {"what", "status"}})["ok"], true);
}

TEST_F(ServerTest, StopSendsCloseFrames) {
  start();
  auto a = client();
  auto b = client();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->request({{"op", "subscribe"}, {"streams", {"state"}}})["ok"], true);
  server_->stop();
  EXPECT_TRUE(a->wait_closed(2s));
  EXPECT_TRUE(b->wait_closed(2s));
  EXPECT_EQ(a->close_code(), 1001);  // going away
  EXPECT_EQ(b->close_code(), 1001);
  server_->stop();  // idempotent
  EXPECT_FALSE(WsClient::connect(port_));
}

TEST_F(ServerTest, BindErrorsNameTheField) {
  start();
  FakeSession other_session(FakeSessionOptions{});
  ServerConfig taken;
  taken.port = port_;
  Server clash(other_session, taken);
  const auto result = clash.start();
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().field, "bind");
  ServerConfig bad;
  bad.bind_address = "not-an-address";
  Server nonsense(other_session, bad);
  const auto bad_result = nonsense.start();
  ASSERT_FALSE(bad_result.ok());
  EXPECT_EQ(bad_result.error().field, "bind");
}

}  // namespace
}  // namespace wheg::net
