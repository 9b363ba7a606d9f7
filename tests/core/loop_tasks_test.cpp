#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include <wheg/core/loop_tasks.hpp>

namespace wheg {
namespace {

TEST(LoopTasks, RunsEachCallOnTheLoopThreadInOrderAndReturnsItsStatus) {
  std::atomic<int> wakes{0};
  LoopTasks tasks([&] { ++wakes; });
  std::atomic<bool> stop{false};
  std::thread::id loop_id;
  std::vector<int> order;  // written by the loop thread only
  std::thread loop([&] {
    loop_id = std::this_thread::get_id();
    while (!stop) {
      for (auto& task : tasks.take()) task();
      std::this_thread::yield();
    }
  });
  std::thread::id ran_on;
  const Status first = tasks.call([&]() -> Status {
    ran_on = std::this_thread::get_id();
    order.push_back(1);
    return {};
  });
  const Status second = tasks.call([&]() -> Status {
    order.push_back(2);
    return Error{"must be in [0, 1]", "rate"};
  });
  stop = true;
  loop.join();
  EXPECT_TRUE(first.ok());
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().field, "rate");
  EXPECT_EQ(ran_on, loop_id);
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  EXPECT_EQ(wakes.load(), 2);
}

TEST(LoopTasks, RefusesCallsOnceClosed) {
  LoopTasks tasks;
  tasks.close();
  bool ran = false;
  const Status s = tasks.call([&]() -> Status {
    ran = true;
    return {};
  });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("stopping"), std::string::npos);
  EXPECT_FALSE(ran);
  EXPECT_FALSE(tasks.pending());
}

TEST(LoopTasks, DropFailsTheCallsStillQueuedSoNoCallerHangs) {
  LoopTasks tasks;
  bool ran = false;
  Status result;
  std::thread caller([&] {
    result = tasks.call([&]() -> Status {
      ran = true;
      return {};
    });
  });
  while (!tasks.pending()) std::this_thread::yield();
  tasks.drop();  // a loop that exits without taking them
  caller.join();
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("stopped"), std::string::npos);
  EXPECT_FALSE(ran);
  EXPECT_FALSE(tasks.call([]() -> Status { return {}; }).ok());  // and closed
}

}  // namespace
}  // namespace wheg
