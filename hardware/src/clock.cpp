#include <time.h>

#include <cerrno>

#include <wheg/hardware/clock.hpp>

namespace wheg::hardware {

Nanoseconds SteadyClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return Nanoseconds(static_cast<Nanoseconds::rep>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

void SteadyClock::sleep_until(Nanoseconds t) {
  if (t <= now()) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t.count() % 1'000'000'000);
  // Absolute deadline: a signal that interrupts the sleep just resumes it.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void ManualClock::sleep_until(Nanoseconds t) {
  if (t <= now_) return;
  now_ = t;
  if (hook_) hook_(now_);
}

}  // namespace wheg::hardware
