#include <algorithm>
#include <cmath>
#include <utility>

#include <wheg/core/tick_timing.hpp>

namespace wheg {

TickTiming::TickTiming(std::size_t window) : errors_s_(std::max<std::size_t>(window, 1), 0.0) {}

void TickTiming::tick(Time now, double expected_period_s) {
  const std::lock_guard lock(mutex_);
  const std::optional<Time> last = std::exchange(last_, now);
  if (!last || !(expected_period_s > 0.0)) return;
  const double period_s = std::chrono::duration<double>(now - *last).count();
  errors_s_[next_] = std::fabs(period_s - expected_period_s);
  next_ = (next_ + 1) % errors_s_.size();
  full_ = full_ || next_ == 0;
}

void TickTiming::restart() {
  const std::lock_guard lock(mutex_);
  last_.reset();
}

TickTiming::Summary TickTiming::summary() const {
  std::vector<double> errors;
  {
    const std::lock_guard lock(mutex_);
    const std::size_t n = full_ ? errors_s_.size() : next_;
    errors.assign(errors_s_.begin(), errors_s_.begin() + static_cast<std::ptrdiff_t>(n));
  }
  Summary s;
  s.periods = errors.size();
  if (errors.empty()) return s;
  const auto rank =
      static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(errors.size()))) - 1;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(rank),
                   errors.end());
  s.period_error_p99_s = errors[rank];
  s.period_error_max_s = *std::max_element(errors.begin(), errors.end());
  return s;
}

}  // namespace wheg
