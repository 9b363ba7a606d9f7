#pragma once
// SIGINT/SIGTERM as a readable descriptor instead of a handler writing a global flag. Make
// it before any thread starts, so that every thread inherits the blocked mask.

#include <signal.h>

namespace wheg::app {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();  // closes the descriptor and restores the signal mask
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  bool raised() const;              // a stop signal arrived (does not wait)
  bool wait(int timeout_ms) const;  // waits up to timeout_ms for one

 private:
  int fd_ = -1;
  sigset_t old_{};
};

}  // namespace wheg::app
