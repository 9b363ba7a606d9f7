// The websocket client's bounded send queue (net/src/send_queue.cpp), without sockets:
// a telemetry frame replaces the waiting one of its stream, the frame being written stays,
// and going past the frame or byte limit says the client is too slow (the server closes it).

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include <wheg/net/send_queue.hpp>

namespace wheg::net {
namespace {

SendQueue::Text text(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

constexpr int kState = 0;
constexpr int kContacts = 2;

TEST(SendQueue, AppendsRepliesInOrderAndCountsBytes) {
  SendQueue queue({.frames = 8, .bytes = 1024});
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.push(text("one"), SendQueue::kNoSlot), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("three"), SendQueue::kNoSlot), SendQueue::Push::appended);
  EXPECT_EQ(queue.frames(), 2u);
  EXPECT_EQ(queue.bytes(), 8u);
  EXPECT_EQ(queue.begin_write(), "one");
  EXPECT_TRUE(queue.writing());
  queue.end_write();
  EXPECT_FALSE(queue.writing());
  EXPECT_EQ(queue.bytes(), 5u);
  EXPECT_EQ(queue.begin_write(), "three");
  queue.end_write();
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.bytes(), 0u);
}

TEST(SendQueue, ATelemetryFrameReplacesTheWaitingOneOfItsStream) {
  SendQueue queue({.frames = 8, .bytes = 1024});
  EXPECT_EQ(queue.push(text("reply"), SendQueue::kNoSlot), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("state 1"), kState), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("contacts 1"), kContacts), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("state 22"), kState), SendQueue::Push::replaced);
  EXPECT_EQ(queue.frames(), 3u);
  EXPECT_EQ(queue.bytes(), 5u + 8u + 10u);
  // The replacement keeps its place in the queue: reply, state 22, contacts 1.
  EXPECT_EQ(queue.begin_write(), "reply");
  queue.end_write();
  EXPECT_EQ(queue.begin_write(), "state 22");
  queue.end_write();
  EXPECT_EQ(queue.begin_write(), "contacts 1");
}

TEST(SendQueue, TheFrameBeingWrittenIsNeverReplaced) {
  SendQueue queue({.frames = 8, .bytes = 1024});
  queue.push(text("state 1"), kState);
  EXPECT_EQ(queue.begin_write(), "state 1");
  EXPECT_EQ(queue.push(text("state 2"), kState), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("state 3"), kState), SendQueue::Push::replaced);
  EXPECT_EQ(queue.frames(), 2u);
  queue.end_write();
  EXPECT_EQ(queue.begin_write(), "state 3");
}

TEST(SendQueue, TelemetryAloneNeverOverflowsTheQueue) {
  SendQueue queue({.frames = 3, .bytes = 1024});
  for (int i = 0; i < 1000; ++i) {
    ASSERT_NE(queue.push(text("state"), kState), SendQueue::Push::over_limit);
    ASSERT_NE(queue.push(text("contacts"), kContacts), SendQueue::Push::over_limit);
  }
  EXPECT_EQ(queue.frames(), 2u);
}

TEST(SendQueue, PastTheFrameLimitTheClientIsTooSlow) {
  SendQueue queue({.frames = 3, .bytes = 1024});
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(queue.push(text("event"), SendQueue::kNoSlot), SendQueue::Push::appended);
  }
  EXPECT_EQ(queue.push(text("event"), SendQueue::kNoSlot), SendQueue::Push::over_limit);
}

TEST(SendQueue, PastTheByteLimitTheClientIsTooSlow) {
  SendQueue queue({.frames = 100, .bytes = 10});
  EXPECT_EQ(queue.push(text("12345"), SendQueue::kNoSlot), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("12345"), SendQueue::kNoSlot), SendQueue::Push::appended);
  EXPECT_EQ(queue.push(text("1"), SendQueue::kNoSlot), SendQueue::Push::over_limit);
  // A replacement that grows a waiting frame counts too, but is not refused by itself.
  SendQueue grown({.frames = 100, .bytes = 10});
  grown.push(text("s"), kState);
  EXPECT_EQ(grown.push(text("state state"), kState), SendQueue::Push::replaced);
  EXPECT_EQ(grown.bytes(), 11u);
  EXPECT_EQ(grown.push(text("x"), SendQueue::kNoSlot), SendQueue::Push::over_limit);
}

TEST(SendQueue, ClosingKeepsOnlyTheFrameBeingWritten) {
  SendQueue queue({.frames = 8, .bytes = 1024});
  queue.push(text("first"), SendQueue::kNoSlot);
  queue.push(text("second"), SendQueue::kNoSlot);
  queue.push(text("state"), kState);
  queue.begin_write();
  queue.keep_in_flight_only();
  EXPECT_EQ(queue.frames(), 1u);
  EXPECT_EQ(queue.bytes(), 5u);
  queue.end_write();
  EXPECT_TRUE(queue.empty());

  SendQueue idle({.frames = 8, .bytes = 1024});
  idle.push(text("waiting"), SendQueue::kNoSlot);
  idle.keep_in_flight_only();
  EXPECT_TRUE(idle.empty());
  EXPECT_EQ(idle.bytes(), 0u);
}

TEST(SendQueue, ClearForgetsEverything) {
  SendQueue queue({.frames = 8, .bytes = 1024});
  queue.push(text("first"), SendQueue::kNoSlot);
  queue.push(text("second"), SendQueue::kNoSlot);
  queue.begin_write();
  queue.abandon_write();
  queue.clear();
  EXPECT_TRUE(queue.empty());
  EXPECT_FALSE(queue.writing());
  EXPECT_EQ(queue.bytes(), 0u);
  queue.end_write();  // a write that ends after the clear finds nothing to remove
  EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace wheg::net
