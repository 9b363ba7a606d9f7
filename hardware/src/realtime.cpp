#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <string>

#include <wheg/hardware/realtime.hpp>

namespace wheg::hardware {

Status make_thread_realtime(pthread_t thread, int priority) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    return Error{"SCHED_FIFO priorities are " + std::to_string(lo) + " to " + std::to_string(hi),
                 "priority"};
  }
  sched_param p{};
  p.sched_priority = priority;
  const int err = pthread_setschedparam(thread, SCHED_FIFO, &p);
  if (err == EPERM) {
    return Error{
        "not permitted to use SCHED_FIFO (needs CAP_SYS_NICE: run as root, with "
        "`chrt -f 50`, or grant rtprio in /etc/security/limits.conf)",
        "realtime"};
  }
  if (err != 0)
    return Error{std::string("pthread_setschedparam: ") + std::strerror(err), "realtime"};
  return {};
}

Status lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    return Error{std::string("mlockall: ") + std::strerror(errno) +
                     " (raise RLIMIT_MEMLOCK or run with CAP_IPC_LOCK)",
                 "realtime"};
  }
  return {};
}

}  // namespace wheg::hardware
