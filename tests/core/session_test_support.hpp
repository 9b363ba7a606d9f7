#pragma once
// Small helpers for tests that drive a Session from outside its loop thread.

#include <chrono>
#include <functional>
#include <string_view>
#include <thread>

#include <wheg/core/session.hpp>

namespace wheg::test {

// Polls `done` until it holds or `timeout` passes; returns its last value.
inline bool eventually(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(3)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

inline SimAction action(SimActionKind kind, std::uint32_t steps = 1, double rate = 1.0) {
  SimAction a;
  a.kind = kind;
  a.steps = steps;
  a.rate = rate;
  return a;
}

// Whether the session's event log holds an event with this code.
inline bool has_event(const Session& s, std::string_view code) {
  for (const auto& e : s.events_after(0, 1000).events) {
    if (e.code == code) return true;
  }
  return false;
}

}  // namespace wheg::test
