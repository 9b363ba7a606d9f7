#pragma once
// The monotonic time the hardware path paces itself by, passed in explicitly so that tests
// can drive it: the backend and the emulator never read a wall clock behind the caller's back.

#include <chrono>
#include <functional>

namespace wheg::hardware {

using Nanoseconds = std::chrono::nanoseconds;

inline constexpr Nanoseconds seconds_to_ns(double s) {
  return Nanoseconds(static_cast<Nanoseconds::rep>(s * 1e9));
}
inline constexpr double ns_to_seconds(Nanoseconds t) {
  return static_cast<double>(t.count()) * 1e-9;
}

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic time since an arbitrary origin.
  virtual Nanoseconds now() const = 0;
  // Returns at or after `t` (immediately when t is past).
  virtual void sleep_until(Nanoseconds t) = 0;
};

// CLOCK_MONOTONIC, absolute-deadline sleeps (no drift from wake-up latency).
class SteadyClock final : public Clock {
 public:
  Nanoseconds now() const override;
  void sleep_until(Nanoseconds t) override;
};

// Time that moves only when told to. sleep_until() jumps to the deadline and then calls the
// hook with the new time, so a test can run a simulated peer (the ODrive emulator) in step
// with the code under test, in one thread, with identical results on every run.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Nanoseconds start = Nanoseconds(0)) : now_(start) {}

  Nanoseconds now() const override { return now_; }
  void sleep_until(Nanoseconds t) override;

  // Moves time forward by dt (calls the hook, like a sleep).
  void advance(Nanoseconds dt) { sleep_until(now_ + dt); }
  void set_hook(std::function<void(Nanoseconds)> hook) { hook_ = std::move(hook); }

 private:
  Nanoseconds now_;
  std::function<void(Nanoseconds)> hook_;
};

}  // namespace wheg::hardware
