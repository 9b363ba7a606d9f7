#pragma once
// ODE's process-wide initialisation and per-thread data (engine-internal). ODE keeps its
// collision caches per thread: every thread that touches a world must call
// ensure_ode_thread() first (facts.md 7: without it two worlds in two threads crash).

namespace wheg::engine::detail {

void ensure_ode_thread();

}  // namespace wheg::engine::detail
