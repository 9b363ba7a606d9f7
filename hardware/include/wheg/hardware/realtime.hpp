#pragma once
// Real-time scheduling for the threads that pace the robot: on a loaded machine a normal
// thread can wait milliseconds for a core, and the 50 Hz command stream jitters with it.
// SCHED_FIFO needs CAP_SYS_NICE (root, or rtprio in /etc/security/limits.conf).

#include <pthread.h>

#include <wheg/core/expected.hpp>

namespace wheg::hardware {

// SCHED_FIFO at `priority` (1..99) for a thread; the error says what to grant when refused.
Status make_thread_realtime(pthread_t thread, int priority);
inline Status make_this_thread_realtime(int priority) {
  return make_thread_realtime(pthread_self(), priority);
}
// Keeps every page of the process in memory (no page fault stalls in the loop).
Status lock_memory();

}  // namespace wheg::hardware
