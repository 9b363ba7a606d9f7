#include "ode_runtime.hpp"

#include <ode/ode.h>

#include <mutex>

namespace wheg::engine::detail {
namespace {

// ODE's per-thread collision data, allocated on a thread's first use and freed when the
// thread ends (worker pools come and go).
struct ThreadData {
  ThreadData() { dAllocateODEDataForThread(dAllocateMaskAll); }
  ~ThreadData() { dCleanupODEAllDataForThread(); }
  ThreadData(const ThreadData&) = delete;
  ThreadData& operator=(const ThreadData&) = delete;
};

}  // namespace

void ensure_ode_thread() {
  // ODE itself is a process-wide library: its initialisation is the one piece of global
  // state the engine cannot avoid. It is never closed; the OS reclaims it at exit.
  static std::once_flag init;
  std::call_once(init, [] { dInitODE2(0); });
  thread_local ThreadData data;
}

}  // namespace wheg::engine::detail
