#include <cmath>

#include <wheg/core/control_loop.hpp>

namespace wheg {

ControlLoop::ControlLoop(Backend& backend, Controller& controller, double period_s)
    : backend_(&backend), controller_(&controller), period_s_(period_s) {}

Status ControlLoop::fail(std::string source, const Error& error) {
  backend_->stop();
  fault_ = LoopFault{last_.state.t_s, std::move(source), error.describe()};
  return Error{fault_->source + ": " + fault_->message, error.field};
}

Status ControlLoop::start(std::uint64_t seed) {
  fault_.reset();
  if (auto s = backend_->configure(); !s) return fail("backend.configure", s.error());
  if (auto s = backend_->activate(); !s) return fail("backend.activate", s.error());
  RobotState state;
  if (auto s = backend_->read(state); !s) return fail("backend.read", s.error());
  if (auto s = controller_->reset(seed, state); !s) return fail("controller.reset", s.error());
  last_ = TickRecord{seq_, state, last_.command, {}};
  return {};
}

Status ControlLoop::start_on(Backend& backend, std::uint64_t seed) {
  backend_ = &backend;
  return start(seed);
}

Status ControlLoop::switch_controller(Controller& controller, std::uint64_t seed) {
  controller_ = &controller;
  return resume(seed);
}

Status ControlLoop::resume(std::uint64_t seed) {
  fault_.reset();
  RobotState state;
  if (auto s = backend_->read(state); !s) return fail("backend.read", s.error());
  if (auto s = controller_->reset(seed, state); !s) return fail("controller.reset", s.error());
  last_ = TickRecord{seq_, state, last_.command, last_.targets};
  return {};
}

Status ControlLoop::tick(const DriveCommand& command) {
  if (fault_) return Error{fault_->source + ": " + fault_->message, {}};

  TickRecord record;
  record.seq = ++seq_;
  record.command = command;
  if (auto s = backend_->read(record.state); !s) return fail("backend.read", s.error());
  last_.state = record.state;

  const ControllerInput input{period_s_, command, record.state};
  if (auto s = controller_->update(input, record.targets); !s) {
    return fail("controller.update", s.error());
  }
  for (std::size_t i = 0; i < kHubCount; ++i) {
    if (!std::isfinite(record.targets.pos_rad[i]) || !std::isfinite(record.targets.vel_rad_s[i])) {
      return fail("controller.update",
                  Error{"non-finite target for hub " + std::to_string(i), "targets"});
    }
  }
  if (auto s = backend_->write(record.targets); !s) return fail("backend.write", s.error());
  if (auto s = backend_->advance(period_s_); !s) return fail("backend.advance", s.error());
  last_ = record;
  return {};
}

}  // namespace wheg
