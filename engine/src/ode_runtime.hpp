#pragma once
// ODE's process-wide initialisation and per-thread data (engine-internal). ODE keeps its
// collision caches per thread: every thread that touches a world must call
// ensure_ode_thread() first (facts.md 7: without it two worlds in two threads crash).

#include <ode/ode.h>

#include <mutex>

namespace wheg::engine::detail {

void ensure_ode_thread();

// Debian's ODE 0.16 is built without ODE_EXT_mt_collisions: OPCODE's trimesh colliders
// keep process-wide caches, so two worlds colliding against triangle meshes at once crash
// (dCollideCCTL). Every dCollide() that involves a trimesh holds this lock; the rest of a
// step (other pairs, the solver) still runs in parallel.
std::mutex& trimesh_collision_mutex();

// Whether a dCollide(a, b) goes through OPCODE and must hold the lock above.
bool needs_trimesh_lock(dGeomID a, dGeomID b);

}  // namespace wheg::engine::detail
