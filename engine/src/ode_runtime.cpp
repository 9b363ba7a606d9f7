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

std::mutex& trimesh_collision_mutex() {
  static std::mutex mutex;  // guards ODE's process-wide OPCODE caches, see the header
  return mutex;
}

bool needs_trimesh_lock(dGeomID a, dGeomID b) {
  return dGeomGetClass(a) == dTriMeshClass || dGeomGetClass(b) == dTriMeshClass;
}

}  // namespace wheg::engine::detail
