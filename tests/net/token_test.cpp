// The token's pure parts (net/src/token.cpp): generation, the token file, how a request
// presents it, the comparison and the throttle.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <cstdio>
#include <random>
#include <set>
#include <string>

#include <wheg/net/token.hpp>

namespace wheg::net {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(Token, GeneratedTokensAreLongUrlSafeAndFresh) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const auto token = generate_token();
    ASSERT_TRUE(token.ok());
    EXPECT_EQ(token->size(), 43u);  // 256 bits in base64url
    EXPECT_EQ(token->find_first_not_of(
                  "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"),
              std::string::npos)
        << *token;
    seen.insert(*token);
  }
  EXPECT_EQ(seen.size(), 100u);
}

class TokenFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(std::random_device{}());
    path_ = fs::temp_directory_path() / ("wheg-token-" + std::to_string(rng()));
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::string& content, unsigned mode) {
    std::ofstream(path_) << content;
    ::chmod(path_.c_str(), mode);
  }
  fs::path path_;
};

TEST_F(TokenFile, TheOwnersFileIsReadAndTrimmed) {
  write("  s3cret-token\n", 0600);
  const auto token = read_token_file(path_);
  ASSERT_TRUE(token.ok()) << token.error().describe();
  EXPECT_EQ(*token, "s3cret-token");
  write("abc", 0400);
  const auto again = read_token_file(path_);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, "abc");
}

TEST_F(TokenFile, AFileOthersCanReadIsRefusedNamingPathAndMode) {
  for (const unsigned mode : {0644u, 0640u, 0604u, 0620u}) {
    write("s3cret", mode);
    const auto token = read_token_file(path_);
    ASSERT_FALSE(token.ok()) << mode;
    const std::string text = token.error().describe();
    EXPECT_NE(text.find(path_.string()), std::string::npos) << text;
    char octal[8];
    std::snprintf(octal, sizeof octal, "%04o", mode);
    EXPECT_NE(text.find(octal), std::string::npos) << text;
    EXPECT_NE(text.find("--token-file"), std::string::npos) << text;
  }
}

TEST_F(TokenFile, MissingEmptyOrLongFilesAreRefused) {
  EXPECT_FALSE(read_token_file(path_).ok());
  write(" \n", 0600);
  EXPECT_NE(read_token_file(path_).error().message.find("empty"), std::string::npos);
  write(std::string(300, 'x'), 0600);
  EXPECT_FALSE(read_token_file(path_).ok());
}

TEST(Token, PresentedInTheQueryOrTheAuthorizationHeader) {
  EXPECT_EQ(presented_token("/ws?token=abc", ""), "abc");
  EXPECT_EQ(presented_token("/data/x.csv?a=1&token=a%2Fb+c&b=2", ""), "a/b c");
  EXPECT_EQ(presented_token("/ws?token=", ""), "");
  EXPECT_EQ(presented_token("/ws?token=%zz", ""), "");  // malformed: presented, wrong
  EXPECT_EQ(presented_token("/ws", "Bearer abc"), "abc");
  EXPECT_EQ(presented_token("/ws", "token abc"), "abc");
  EXPECT_EQ(presented_token("/ws?token=q", "Bearer h"), "q");
  EXPECT_FALSE(presented_token("/ws", "").has_value());
  EXPECT_FALSE(presented_token("/ws?tokens=abc&xtoken=abc", "Basic abc").has_value());
}

TEST(Token, SameToken) {
  EXPECT_TRUE(same_token("abc", "abc"));
  EXPECT_FALSE(same_token("abd", "abc"));
  EXPECT_FALSE(same_token("ab", "abc"));
  EXPECT_FALSE(same_token("abcd", "abc"));
  EXPECT_FALSE(same_token("", "abc"));
}

TEST(Token, ThrottleDoublesTheDelayAndClosesAtTheLimit) {
  TokenThrottle throttle(3, 250ms);
  const auto first = throttle.fail();
  EXPECT_EQ(first.delay, 250ms);
  EXPECT_FALSE(first.close);
  EXPECT_EQ(throttle.fail().delay, 500ms);
  const auto third = throttle.fail();
  EXPECT_EQ(third.delay, 1000ms);
  EXPECT_TRUE(third.close);
  EXPECT_EQ(third.failures, 3u);
}

}  // namespace
}  // namespace wheg::net
