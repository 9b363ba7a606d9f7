#pragma once
// How evenly a real-time loop ticks: the error of each period between two tick starts
// against the period the loop was asked to keep, over a sliding window. The loop thread
// calls tick(); any thread may read summary(). Used by the sessions for `get status`.

#include <chrono>
#include <cstddef>
#include <mutex>
#include <optional>
#include <vector>

namespace wheg {

class TickTiming {
 public:
  using Time = std::chrono::steady_clock::time_point;

  explicit TickTiming(std::size_t window = 3000);  // 60 s at 50 Hz

  // Loop thread: a tick starts at `now`; `expected_period_s` is what the pacing aims at
  // (period / rate). Non-positive (as fast as possible) or after restart(): not counted.
  void tick(Time now, double expected_period_s);
  // The next tick starts a new run (pause, step, rate change): no period across the gap.
  void restart();

  struct Summary {
    std::size_t periods = 0;          // periods in the window
    double period_error_p99_s = 0.0;  // |period - expected|, 99th percentile
    double period_error_max_s = 0.0;
  };
  Summary summary() const;

 private:
  mutable std::mutex mutex_;
  std::vector<double> errors_s_;  // ring buffer
  std::size_t next_ = 0;
  bool full_ = false;
  std::optional<Time> last_;
};

}  // namespace wheg
