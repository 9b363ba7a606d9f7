// The robot's SessionBackend: what reset, pause and faults mean on real motors (the
// SessionRunner in core does the rest).

#include <wheg/hardware/hardware_session.hpp>
#include <wheg/hardware/realtime.hpp>
#include <wheg/hardware/robot_parts.hpp>
#include <wheg/robot/session_config.hpp>

namespace wheg::hardware {
namespace {

class HardwareSessionBackend final : public SessionBackend {
 public:
  HardwareSessionBackend(HardwareSessionConfig config, RobotParts parts, CanBus& bus, Clock& clock)
      : config_(std::move(config)),
        parts_(std::move(parts)),
        clock_(clock),
        backend_(config_.robot, bus, clock, config_.hardware),
        scene_name_("hardware (" + config_.bus_name + ")"),
        scene_json_(hardware_scene_json(parts_, scene_name_, 1)) {}

  Status configure() { return backend_.configure(); }

  SessionPolicy policy() const override {
    SessionPolicy p;
    p.real_time_only = true;
    p.pause_is_emergency_stop = true;
    // On the real robot a silent operator is a fault like any other.
    p.deadman_is_fault = true;
    p.faults_latch = true;
    p.stopped_note = "all axes commanded IDLE; sim reset clears the fault and re-activates";
    return p;
  }
  void attach(SessionHost& host) override { host_ = &host; }
  Backend& backend() override { return backend_; }

  void on_loop_thread() override {
    if (config_.realtime_priority <= 0) return;
    if (auto s = make_this_thread_realtime(config_.realtime_priority); !s) {
      host_->publish(EventKind::info, "normal_priority", "loop",
                     "normal priority: " + s.error().describe());
    }
  }

  std::string scene_name() const override { return scene_name_; }
  std::string scene_json() const override { return scene_json_; }
  std::uint64_t scene_revision() const override { return 1; }

  void describe(const TickRecord& last, const RobotState& state, Snapshot& snap) override {
    parts_.poses(state.hubs, last.command.h_m, part_poses_);
    snap.parts = part_poses_;
  }

  std::string fault_reason() const override { return backend_.fault_reason(); }
  void emergency_stop(std::string_view reason) override { backend_.emergency_stop(reason); }

  bool idle(double period_s, RobotState& state) override {
    // Keep draining the bus (so it never fills) at the control period, and report what the
    // boards still send (wheels turned by hand).
    RobotState observed = state;
    if (backend_.observe(observed)) state = observed;
    clock_.sleep_until(clock_.now() + seconds_to_ns(period_s));
    return true;
  }

  Status reset(std::uint64_t /*seed*/) override {
    backend_.clear_fault();
    return {};
  }

 private:
  HardwareSessionConfig config_;
  RobotParts parts_;
  Clock& clock_;
  HardwareBackend backend_;
  SessionHost* host_ = nullptr;
  const std::string scene_name_;
  const std::string scene_json_;  // fixed: the parts' shapes do not change
  std::vector<PartPose> part_poses_;
};

}  // namespace

Expected<std::unique_ptr<SessionRunner>> make_hardware_session(HardwareSessionConfig config,
                                                               ControllerCatalog catalog,
                                                               CanBus& bus, Clock& clock) {
  auto parts = RobotParts::build(config.robot);
  if (!parts) return parts.error();
  config.session.rate = 1.0;
  SessionRunnerConfig runner = session_runner_config(config.robot, config.session);
  auto backend = std::make_unique<HardwareSessionBackend>(std::move(config),
                                                          std::move(parts).value(), bus, clock);
  if (auto s = backend->configure(); !s) return s.error();
  return SessionRunner::create(std::move(runner), std::move(catalog), std::move(backend));
}

}  // namespace wheg::hardware
