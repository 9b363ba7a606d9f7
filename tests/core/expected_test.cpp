#include <gtest/gtest.h>

#include <string>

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

}  // namespace
}  // namespace wheg
