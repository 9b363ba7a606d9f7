// update() allocates nothing in steady running, host side and plugin side alike. Counts
// calls of the replaceable global operator new, which the plugins' code binds to as well.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// noinline: once inlined next to a new-expression, GCC flags the free() as mismatched.
__attribute__((noinline)) void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace wheg::test {
namespace {

TEST(ControllerUpdate, DoesNotAllocate) {
  for (const char* name : {"direct", "kuramoto", "hopf", "vanderpol"}) {
    auto c = make(name);
    ASSERT_TRUE(c);
    RobotState state = collapsed_start();
    ASSERT_TRUE(c->reset(1, state));
    const DriveCommand command{0.15, 0.0, 0.10, WheelMode::legged};
    HubTargets targets;
    ASSERT_TRUE(c->update({0.02, command, state}, targets));  // first tick asks the kinematics
    const long before = g_allocations.load();
    for (int k = 0; k < 200; ++k) {
      const Status s = c->update({0.02, command, state}, targets);
      ASSERT_TRUE(s.ok());
      for (std::size_t h = 0; h < kHubCount; ++h) state.hubs[h].pos_rad = targets.pos_rad[h];
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << name;
  }
}

}  // namespace
}  // namespace wheg::test
