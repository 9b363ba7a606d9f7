// The core helpers every Session uses for its fast paths (core/session.hpp): the command
// mailbox with its deadman, the snapshot slot and the event log. Tested here, next to the
// network layer that depends on their behaviour.

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include <wheg/core/session.hpp>

namespace wheg {
namespace {

using namespace std::chrono_literals;

DriveRequest moving(SteadyTime at, double deadman_s = 0.5) {
  DriveRequest r;
  r.command = {0.3, 0.1, 0.12, WheelMode::rolling};
  r.deadman_s = deadman_s;
  r.received = at;
  return r;
}

TEST(DriveMailbox, LatestValueWins) {
  const auto t0 = std::chrono::steady_clock::now();
  DriveMailbox box;
  auto a = moving(t0);
  auto b = moving(t0);
  b.command.v_m_s = -0.2;
  box.post(a);
  box.post(b);
  const auto take = box.take(t0 + 10ms);
  EXPECT_EQ(take.command, b.command);
  EXPECT_FALSE(take.deadman_stopped);
}

TEST(DriveMailbox, DeadmanStopsAMovingCommandOnce) {
  const auto t0 = std::chrono::steady_clock::now();
  DriveMailbox box;
  box.post(moving(t0, 0.2));
  EXPECT_FALSE(box.take(t0 + 150ms).deadman_stopped);
  const auto first = box.take(t0 + 250ms);
  EXPECT_TRUE(first.deadman_stopped);
  EXPECT_TRUE(first.deadman_tripped);
  EXPECT_EQ(first.command.v_m_s, 0.0);
  EXPECT_EQ(first.command.w_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(first.command.h_m, 0.12);  // height and mode are kept
  EXPECT_EQ(first.command.mode, WheelMode::rolling);
  const auto second = box.take(t0 + 300ms);
  EXPECT_TRUE(second.deadman_stopped);
  EXPECT_FALSE(second.deadman_tripped);  // one event per trip
  // A fresh command re-arms it.
  box.post(moving(t0 + 400ms, 0.2));
  EXPECT_FALSE(box.take(t0 + 450ms).deadman_stopped);
  EXPECT_TRUE(box.take(t0 + 700ms).deadman_tripped);
}

TEST(DriveMailbox, StandingStillNeverTrips) {
  const auto t0 = std::chrono::steady_clock::now();
  DriveMailbox box;
  auto still = moving(t0, 0.1);
  still.command.v_m_s = 0.0;
  still.command.w_rad_s = 0.0;
  box.post(still);
  EXPECT_FALSE(box.take(t0 + 10s).deadman_stopped);
}

TEST(DriveMailbox, StopNowKeepsHeightAndMode) {
  const auto t0 = std::chrono::steady_clock::now();
  DriveMailbox box;
  box.post(moving(t0));
  box.stop_now();
  const auto take = box.take(t0);
  EXPECT_EQ(take.command.v_m_s, 0.0);
  EXPECT_DOUBLE_EQ(take.command.h_m, 0.12);
}

TEST(SnapshotSlot, SharesTheLatest) {
  SnapshotSlot slot;
  EXPECT_EQ(slot.load(), nullptr);
  auto s = std::make_shared<Snapshot>();
  s->seq = 4;
  slot.publish(s);
  const auto held = slot.load();
  slot.publish(std::make_shared<Snapshot>());
  EXPECT_EQ(held->seq, 4u);  // readers keep their value while the loop moves on
  EXPECT_EQ(slot.load()->seq, 0u);
}

TEST(SnapshotSlot, ConcurrentPublishAndLoad) {
  SnapshotSlot slot;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= 20000; ++i) {
      auto s = std::make_shared<Snapshot>();
      s->seq = i;
      slot.publish(std::move(s));
    }
    done = true;
  });
  std::uint64_t last = 0;
  while (!done) {
    if (const auto s = slot.load()) {
      EXPECT_GE(s->seq, last);
      last = s->seq;
    }
  }
  writer.join();
  EXPECT_EQ(slot.load()->seq, 20000u);
}

TEST(EventLog, CursorsAndOverflow) {
  EventLog log(4);
  EXPECT_TRUE(log.after(0, 10).events.empty());
  for (int i = 0; i < 3; ++i) log.push(0.1 * i, EventKind::info, "note", "test", std::to_string(i));
  auto batch = log.after(0, 10);
  ASSERT_EQ(batch.events.size(), 3u);
  EXPECT_EQ(batch.events[0].seq, 1u);
  EXPECT_EQ(batch.events[2].message, "2");
  EXPECT_EQ(batch.missed, 0u);
  EXPECT_EQ(log.after(2, 10).events.size(), 1u);
  EXPECT_EQ(log.after(1, 1).events.size(), 1u);
  EXPECT_TRUE(log.after(3, 10).events.empty());
  EXPECT_TRUE(log.after(~std::uint64_t{0}, 10).events.empty());

  for (int i = 3; i < 10; ++i) log.push(0.0, EventKind::fault, "fault", "test", std::to_string(i));
  batch = log.after(0, 10);
  ASSERT_EQ(batch.events.size(), 4u);  // capacity
  EXPECT_EQ(batch.events.front().seq, 7u);
  EXPECT_EQ(batch.missed, 6u);
  EXPECT_EQ(log.last_seq(), 10u);
}

}  // namespace
}  // namespace wheg
