// The HTTP size limits, without sockets (server_test.cpp checks them over real
// sockets).

#include <gtest/gtest.h>

#include <string>

#include <wheg/net/http_limits.hpp>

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

}  // namespace
}  // namespace wheg::net
