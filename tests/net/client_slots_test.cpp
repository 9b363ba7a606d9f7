// The websocket client slots' pure part (net/src/client_slots.cpp): watchers, the reserve
// kept for the control holder, and the promotion that frees the reserve again.

#include <gtest/gtest.h>

#include <wheg/net/client_slots.hpp>

namespace wheg::net {
namespace {

TEST(ServerSlots, WatchersFirstThenTheReserveThenNone) {
  ClientSlots slots({.watchers = 2, .reserve = 1});
  EXPECT_EQ(slots.admit(1), SlotKind::watcher);
  EXPECT_EQ(slots.admit(2), SlotKind::watcher);
  EXPECT_EQ(slots.admit(3), SlotKind::reserve);
  EXPECT_EQ(slots.admit(4), std::nullopt);
  slots.release(3);
  EXPECT_EQ(slots.admit(5), SlotKind::reserve);
  slots.release(1);
  EXPECT_EQ(slots.admit(6), SlotKind::watcher);
  EXPECT_EQ(slots.count(SlotKind::watcher), 2u);
  EXPECT_EQ(slots.count(SlotKind::reserve), 1u);
}

TEST(ServerSlots, APromotedHolderTakesTheOldestWatchersSlot) {
  ClientSlots slots({.watchers = 2, .reserve = 1});
  slots.admit(1);
  slots.admit(2);
  slots.admit(3);
  EXPECT_EQ(slots.promote(3), 1u);
  EXPECT_EQ(slots.kind(3), SlotKind::watcher);
  EXPECT_EQ(slots.kind(1), std::nullopt);
  EXPECT_EQ(slots.count(SlotKind::watcher), 2u);
  EXPECT_EQ(slots.count(SlotKind::reserve), 0u);
  slots.release(1);  // the evicted watcher leaves later: its slot is 3's already
  EXPECT_EQ(slots.count(SlotKind::watcher), 2u);
  EXPECT_EQ(slots.admit(4), SlotKind::reserve);  // the reserve is free for the next one
}

TEST(ServerSlots, APromotionIntoAFreeWatcherSlotEvictsNobody) {
  ClientSlots slots({.watchers = 2, .reserve = 1});
  slots.admit(1);
  slots.admit(2);
  slots.admit(3);
  slots.release(2);
  EXPECT_EQ(slots.promote(3), std::nullopt);
  EXPECT_EQ(slots.kind(1), SlotKind::watcher);
  EXPECT_EQ(slots.count(SlotKind::watcher), 2u);
  EXPECT_EQ(slots.count(SlotKind::reserve), 0u);
}

TEST(ServerSlots, OnlyReserveClientsArePromoted) {
  ClientSlots slots({.watchers = 1, .reserve = 1});
  slots.admit(1);
  EXPECT_EQ(slots.promote(1), std::nullopt);
  EXPECT_EQ(slots.promote(42), std::nullopt);
  EXPECT_EQ(slots.count(SlotKind::watcher), 1u);
}

TEST(ServerSlots, WithoutWatcherSlotsTheReserveStillAdmitsTheHolder) {
  ClientSlots slots({.watchers = 0, .reserve = 1});
  EXPECT_EQ(slots.admit(1), SlotKind::reserve);
  EXPECT_EQ(slots.promote(1), std::nullopt);
  EXPECT_EQ(slots.kind(1), SlotKind::watcher);
  EXPECT_EQ(slots.admit(2), SlotKind::reserve);
}

}  // namespace
}  // namespace wheg::net
