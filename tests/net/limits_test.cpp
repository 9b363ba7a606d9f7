// The HTTP size limits and the slow-request lanes, without sockets (server_test.cpp checks
// them over real sockets).

#include <gtest/gtest.h>

#include <string>

#include <wheg/net/http_limits.hpp>
#include <wheg/net/slow_requests.hpp>

namespace wheg::net {
namespace {

const HttpLimits kLimits{};

TEST(HttpLimits, ALongHeadIsTheUrlOrTheHeaderFields) {
  const std::string long_url = "/" + std::string(kLimits.target_bytes + 1, 'a');
  // The request line never ended within the limit: the URL is what is long.
  EXPECT_EQ(classify_long_head("GET " + long_url, kLimits), HttpOverflow::target);
  EXPECT_EQ(classify_long_head("GET " + long_url + " HTTP/1.1\r\nHost: x\r\n", kLimits),
            HttpOverflow::target);
  const std::string fields = "Host: x\r\nX-Pad: " + std::string(20000, 'p');
  EXPECT_EQ(classify_long_head("GET /index.html HTTP/1.1\r\n" + fields, kLimits),
            HttpOverflow::header);
  // A URL just at its limit, with long fields: the fields.
  const std::string at_limit = "/" + std::string(kLimits.target_bytes - 1, 'a');
  EXPECT_EQ(classify_long_head("GET " + at_limit + " HTTP/1.1\r\n" + fields, kLimits),
            HttpOverflow::header);
  EXPECT_EQ(classify_long_head("garbage\r\n" + fields, kLimits), HttpOverflow::header);
}

TEST(HttpLimits, TargetsAndAnswers) {
  EXPECT_EQ(check_target(std::string(kLimits.target_bytes, 'a'), kLimits), HttpOverflow::none);
  EXPECT_EQ(check_target(std::string(kLimits.target_bytes + 1, 'a'), kLimits),
            HttpOverflow::target);
  const auto url = refusal_for(HttpOverflow::target, kLimits);
  EXPECT_EQ(url.status, 414);
  EXPECT_EQ(url.body, "URLs are limited to 8192 bytes\n");
  const auto header = refusal_for(HttpOverflow::header, kLimits);
  EXPECT_EQ(header.status, 431);
  EXPECT_NE(header.body.find("16384"), std::string::npos) << header.body;
  const auto body = refusal_for(HttpOverflow::body, kLimits);
  EXPECT_EQ(body.status, 413);
  EXPECT_NE(body.body.find("65536"), std::string::npos) << body.body;
}

TEST(SlowRequestGate, TheHolderHasALaneOfItsOwn) {
  SlowRequestGate gate(SlowRequestLimits{4, 2});
  // Two watchers fill the watchers' lane, two requests each.
  for (std::uint64_t watcher : {2u, 2u, 3u, 3u}) {
    const auto lane = gate.enter(watcher, false);
    ASSERT_TRUE(lane.ok());
    EXPECT_EQ(*lane, SlowLane::watchers);
  }
  const auto third = gate.enter(2, false);
  ASSERT_FALSE(third.ok());
  EXPECT_NE(third.error().message.find("waiting"), std::string::npos);
  EXPECT_FALSE(gate.enter(4, false).ok());  // the lane is full
  // The holder is not affected, up to its lane's cap (not the per-client one).
  for (int i = 0; i < 4; ++i) {
    const auto lane = gate.enter(1, true);
    ASSERT_TRUE(lane.ok()) << i;
    EXPECT_EQ(*lane, SlowLane::holder);
  }
  EXPECT_FALSE(gate.enter(1, true).ok());
  EXPECT_EQ(gate.in_lane(SlowLane::holder), 4u);
  EXPECT_EQ(gate.in_lane(SlowLane::watchers), 4u);

  gate.leave(2, SlowLane::watchers);
  EXPECT_FALSE(gate.enter(3, false).ok());  // its own cap still
  EXPECT_TRUE(gate.enter(4, false).ok());
  gate.leave(1, SlowLane::holder);
  EXPECT_TRUE(gate.enter(1, true).ok());
}

}  // namespace
}  // namespace wheg::net
