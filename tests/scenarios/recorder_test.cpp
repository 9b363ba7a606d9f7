// The CSV recorder: its columns, one row a tick, numbers that read back exactly, and the
// same columns from a Snapshot (what the server's `record` op will write).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <wheg/core/recorder.hpp>

namespace wheg::engine {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

TickRecord tick() {
  TickRecord t;
  t.seq = 3;
  t.state.t_s = 0.06;
  t.state.body_pose.p_world_body_m = {1.0 / 3.0, -2.5, 0.1};
  t.state.body_pose.q_world_body = {std::cos(0.25), 0.0, 0.0, std::sin(0.25)};  // yaw 0.5
  for (std::size_t i = 0; i < kHubCount; ++i) {
    t.state.hubs[i] = {0.1 * static_cast<double>(i), -0.01 * static_cast<double>(i)};
    t.targets.pos_rad[i] = 1.0 + static_cast<double>(i);
    t.targets.vel_rad_s[i] = 2.0 + static_cast<double>(i);
  }
  t.command = {0.15, -0.2, 0.1, WheelMode::legged};
  return t;
}

TEST(Recorder, ColumnsNameEveryQuantity) {
  const std::vector<std::string> names{"phase_0_rad", "freq_0_rad_s"};
  const auto c = Recorder::columns(names);
  ASSERT_EQ(c.size(), 9U + 4U * kHubCount + 4U + 2U);
  EXPECT_EQ(c[0], "t_s");
  EXPECT_EQ(c[1], "x_m");
  EXPECT_EQ(c[4], "qw");
  EXPECT_EQ(c[8], "yaw_rad");
  EXPECT_EQ(c[9], "hub0_pos_rad");
  EXPECT_EQ(c[10], "hub0_vel_rad_s");
  EXPECT_EQ(c[11], "target0_pos_rad");
  EXPECT_EQ(c[12], "target0_vel_rad_s");
  EXPECT_EQ(c[9 + 4 * 7], "hub7_pos_rad");
  EXPECT_EQ(c[41], "cmd_v_m_s");
  EXPECT_EQ(c[44], "cmd_mode");
  EXPECT_EQ(c[45], "ctl_phase_0_rad");
  EXPECT_EQ(c[46], "ctl_freq_0_rad_s");
}

TEST(Recorder, RowsReadBackExactly) {
  const std::vector<std::string> names{"phase_0_rad"};
  std::ostringstream out;
  Recorder rec(out, names);
  const TickRecord t = tick();
  const double state[] = {0.1 + 0.2};
  rec.write(t, state);
  rec.write(t, {});  // a short state row stays rectangular
  EXPECT_EQ(rec.rows(), 2U);
  ASSERT_TRUE(rec.close().ok());
  std::istringstream in(out.str());
  std::string header, row, short_row;
  std::getline(in, header);
  std::getline(in, row);
  std::getline(in, short_row);
  const auto h = split(header);
  const auto r = split(row);
  ASSERT_EQ(h.size(), rec.column_count());
  ASSERT_EQ(r.size(), h.size());
  EXPECT_EQ(split(short_row).size(), h.size());
  EXPECT_EQ(std::strtod(r[0].c_str(), nullptr), 0.06);
  EXPECT_EQ(std::strtod(r[1].c_str(), nullptr), 1.0 / 3.0);  // shortest round trip
  EXPECT_NEAR(std::strtod(r[8].c_str(), nullptr), 0.5, 1e-15);
  EXPECT_EQ(std::strtod(r[9 + 4 * 2 + 2].c_str(), nullptr), 3.0);  // target2_pos_rad
  EXPECT_EQ(r[41], "0.15");
  EXPECT_EQ(r[44], "1");
  EXPECT_EQ(std::strtod(r[45].c_str(), nullptr), 0.1 + 0.2);
}

TEST(Recorder, SnapshotGivesTheSameRow) {
  const TickRecord t = tick();
  Snapshot s;
  s.state = t.state;
  s.command = t.command;
  s.targets = t.targets;
  s.controller_state_values = {0.25};
  const std::vector<std::string> names{"x"};
  std::ostringstream a, b;
  {
    Recorder ra(a, names);
    ra.write(t, s.controller_state_values);
    Recorder rb(b, names);
    rb.write(s);
  }
  EXPECT_EQ(a.str(), b.str());
}

TEST(Recorder, OpenCreatesFoldersAndReportsFailures) {
  const auto dir = std::filesystem::temp_directory_path() / "wheg_recorder_test" / "a" / "b";
  std::filesystem::remove_all(dir.parent_path().parent_path());
  auto rec = Recorder::open(dir / "trial-00.csv", {});
  ASSERT_TRUE(rec.ok()) << rec.error().describe();
  rec.value().write(tick(), {});
  ASSERT_TRUE(rec.value().close().ok());
  std::ifstream in(dir / "trial-00.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,z_m,", 0), 0U);
  // A file inside a "folder" that is a file cannot be opened.
  auto bad = Recorder::open(dir / "trial-00.csv" / "x.csv", {});
  EXPECT_FALSE(bad.ok());
}

}  // namespace
}  // namespace wheg::engine
