#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <wheg/core/session_recording.hpp>

namespace wheg {
namespace {

class SessionRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("wheg_session_recording_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SessionRecordingTest, StartsWritesAndStopsWithTheRowCount) {
  SessionRecording rec(dir_);
  const std::vector<std::string> names{"phase_0_rad"};
  auto started = rec.apply({true, ""}, 42, names);
  ASSERT_TRUE(started.ok()) << started.error().describe();
  EXPECT_EQ(started->file, "record-42.csv");  // a name from the tick when none is given
  EXPECT_TRUE(rec.info().recording);
  TickRecord tick;
  const double phase[] = {0.5};
  for (int i = 0; i < 3; ++i) rec.write(tick, phase);
  EXPECT_EQ(rec.info().rows, 3U);
  auto stopped = rec.apply({false, ""}, 45, names);
  ASSERT_TRUE(stopped.ok());
  EXPECT_FALSE(stopped->recording);
  EXPECT_EQ(stopped->rows, 3U);
  rec.write(tick, phase);  // after stop: nothing
  std::ifstream csv(dir_ / "record-42.csv");
  std::string line;
  std::string last;
  std::size_t lines = 0;
  while (std::getline(csv, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, 4U);  // header + 3 rows
  EXPECT_EQ(last.substr(last.rfind(',') + 1), "0.5") << last;  // the controller state column
}

TEST_F(SessionRecordingTest, RefusesWhatCannotBeDoneNamingTheField) {
  SessionRecording rec(dir_);
  auto stop = rec.apply({false, ""}, 0, {});
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.error().field, "action");
  for (const char* bad : {"../x.csv", "a/b.csv", ".hidden.csv", "x.txt", "x y.csv"}) {
    auto r = rec.apply({true, bad}, 0, {});
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().field, "file") << bad;
  }
  ASSERT_TRUE(rec.apply({true, "a.csv"}, 0, {}).ok());
  auto twice = rec.apply({true, "b.csv"}, 0, {});
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().field, "action");
  EXPECT_EQ(rec.info().file, "a.csv");
}

}  // namespace
}  // namespace wheg
