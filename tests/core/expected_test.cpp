#include <gtest/gtest.h>

#include <csignal>
#include <string>
#include <utility>

#include <wheg/core/expected.hpp>

namespace wheg {
namespace {

TEST(Expected, HoldsValueOrError) {
  Expected<int> good = 3;
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);

  Expected<int> bad = Error{"must be > 0", "wheels[2].four_bar.CB_m"};
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().describe(), "wheels[2].four_bar.CB_m: must be > 0");
}

TEST(Status, DescribesWithoutField) {
  Status s = Error{"cannot open", ""};
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.error().describe(), "cannot open");
  EXPECT_TRUE(Status::success().ok());
}

// Misuse aborts in whatever build type this runs in: release builds define NDEBUG, so these
// pass there only because the checks do not rest on assert.
TEST(ExpectedDeathTest, ValueOnErrorAborts) {
  Expected<int> bad = Error{"must be > 0", "h_m"};
  EXPECT_EXIT((void)bad.value(), testing::KilledBySignal(SIGABRT),
              "Expected::value\\(\\) called on an error: h_m: must be > 0");
  EXPECT_EXIT((void)std::move(bad).value(), testing::KilledBySignal(SIGABRT),
              "Expected::value\\(\\) called on an error");
  const Expected<std::string> bad_string = Error{"cannot open", ""};
  EXPECT_EXIT((void)bad_string->size(), testing::KilledBySignal(SIGABRT),
              "Expected::value\\(\\) called on an error: cannot open");
}

TEST(ExpectedDeathTest, ErrorOnValueAborts) {
  Expected<int> good = 3;
  EXPECT_EXIT((void)good.error(), testing::KilledBySignal(SIGABRT),
              "Expected::error\\(\\) called on a value");
  Status fine = Status::success();
  EXPECT_EXIT((void)fine.error(), testing::KilledBySignal(SIGABRT),
              "Status::error\\(\\) called on success");
}

}  // namespace
}  // namespace wheg
