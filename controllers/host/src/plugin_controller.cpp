// wheg::Controller around a plugin instance, and the robot facts and kinematics callback
// that the host hands to plugins.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include <wheg/controller_api.h>
#include <wheg/controllers/host.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>

#include "plugin_library.hpp"

namespace wheg::controllers {
namespace {

void copy_message(char* buffer, std::size_t size, const std::string& text) {
  if (buffer == nullptr || size == 0) return;
  std::snprintf(buffer, size, "%s", text.c_str());
}

// Owns everything the C side points to; heap-allocated so the addresses stay put.
struct KinematicsContext {
  RobotDescription robot;
  RobotFacts facts;
  wheg_robot_facts c_facts{};
};

int extension_callback(void* context, int wheel, double h_m, wheg_extension* out, char* message,
                       std::size_t message_size) noexcept {
  try {
    const auto* ctx = static_cast<const KinematicsContext*>(context);
    if (ctx == nullptr || out == nullptr || wheel < 0 || wheel >= static_cast<int>(kWheelCount)) {
      copy_message(message, message_size, "extension_for_height: bad wheel or null pointer");
      return WHEG_ERR_BAD_INPUT;
    }
    if (!(h_m >= ctx->facts.height_min_m && h_m <= ctx->facts.height_max_m)) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "h_m = %.4f m is outside the valid height range [%.4f, %.4f] m", h_m,
                    ctx->facts.height_min_m, ctx->facts.height_max_m);
      copy_message(message, message_size, text);
      return WHEG_ERR_BAD_COMMAND;
    }
    const WheelModule& w = ctx->robot.wheels[static_cast<std::size_t>(wheel)];
    auto ext = kin::extension_for_height(w.four_bar, w.n_arcs, h_m);
    if (!ext) {
      copy_message(message, message_size, ext.error().describe());
      return WHEG_ERR_BAD_COMMAND;
    }
    // The tip straight below the centre, on the same branch the kinematics uses.
    const double below_m = std::max(0.0, h_m - w.four_bar.tip_radius_m);
    auto hubs = kin::arc_ik(w.four_bar, kin::Vec2{0.0, -below_m});
    if (!hubs) {
      copy_message(message, message_size, hubs.error().describe());
      return WHEG_ERR_BAD_COMMAND;
    }
    const double step = 2.0 * std::numbers::pi / w.n_arcs;
    double outer = std::fmod(hubs->outer_rad, step);
    if (outer < 0.0) outer += step;
    if (outer >= step) outer = 0.0;
    out->offset_max_extension_rad = ext->offset_at_max_extension_rad;
    out->offset_below_rad = ext->offset_below_rad;
    out->amplitude_rad = ext->amplitude_rad;
    out->outer_below_rad = outer;
    return WHEG_OK;
  } catch (...) {
    copy_message(message, message_size, "extension_for_height: internal error");
    return WHEG_ERR_INTERNAL;
  }
}

const char* code_name(int code) {
  switch (code) {
    case WHEG_ERR_BAD_PARAMETER:
      return "bad parameter";
    case WHEG_ERR_BAD_COMMAND:
      return "command refused";
    case WHEG_ERR_BAD_ROBOT:
      return "robot not supported";
    case WHEG_ERR_BAD_INPUT:
      return "bad input";
    case WHEG_ERR_NO_MEMORY:
      return "out of memory";
    case WHEG_ERR_INTERNAL:
      return "internal error";
    default:
      return "error";
  }
}

void fill_state(const RobotState& state, wheg_controller_input& in) {
  in.t_s = state.t_s;
  for (std::size_t i = 0; i < kHubCount; ++i) {
    in.hub_pos_rad[i] = state.hubs[i].pos_rad;
    in.hub_vel_rad_s[i] = state.hubs[i].vel_rad_s;
  }
  in.has_body_pose = state.has_body_pose ? 1 : 0;
  for (std::size_t i = 0; i < 3; ++i) in.p_world_body_m[i] = state.body_pose.p_world_body_m[i];
  for (std::size_t i = 0; i < 4; ++i) in.q_world_body[i] = state.body_pose.q_world_body[i];
}

void fill_command(const DriveCommand& command, wheg_controller_input& in) {
  in.v_m_s = command.v_m_s;
  in.w_rad_s = command.w_rad_s;
  in.h_m = command.h_m;
  in.mode = command.mode == WheelMode::legged ? WHEG_MODE_LEGGED : WHEG_MODE_ROLLING;
}

class PluginController final : public Controller {
 public:
  PluginController(std::shared_ptr<const PluginLibrary> library,
                   std::unique_ptr<KinematicsContext> kin, void* instance)
      : library_(std::move(library)),
        kin_(std::move(kin)),
        instance_(instance),
        names_(library_->info().state_names),
        values_(names_.size(), 0.0) {}

  ~PluginController() override {
    try {
      library_->table().destroy(instance_);
    } catch (...) {
    }
  }

  std::string_view name() const override { return library_->info().name; }

  Status reset(std::uint64_t seed, const RobotState& state) override {
    wheg_controller_input in{};
    fill_state(state, in);
    fill_command(DriveCommand{}, in);
    in.dt_s = 0.0;
    message_[0] = '\0';
    int rc = WHEG_ERR_INTERNAL;
    try {
      rc = library_->table().reset(instance_, seed, &in, message_.data(), message_.size());
    } catch (...) {
      return fault_now("reset let an exception escape");
    }
    if (rc != WHEG_OK) return plugin_error("reset", rc);
    std::fill(values_.begin(), values_.end(), 0.0);
    fault_.reset();
    return {};
  }

  Status update(const ControllerInput& input, HubTargets& targets) override {
    if (fault_) return *fault_;
    wheg_controller_input in{};
    fill_state(input.state, in);
    fill_command(input.command, in);
    in.dt_s = input.dt_s;
    wheg_controller_output out{};
    out.state = values_.data();
    out.state_count = values_.size();
    message_[0] = '\0';
    int rc = WHEG_ERR_INTERNAL;
    try {
      rc = library_->table().update(instance_, &in, &out, message_.data(), message_.size());
    } catch (...) {
      return fault_now("update let an exception escape; the controller is stopped");
    }
    if (rc != WHEG_OK) return plugin_error("update", rc);
    for (std::size_t i = 0; i < kHubCount; ++i) {
      if (!std::isfinite(out.pos_rad[i]) || !std::isfinite(out.vel_rad_s[i])) {
        return fault_now("update produced a non-finite target for hub " + std::to_string(i) +
                         "; the controller is stopped");
      }
    }
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (!std::isfinite(values_[i])) {
        return fault_now("update produced a non-finite state value " + names_[i] +
                         "; the controller is stopped");
      }
    }
    targets.pos_rad = std::to_array(out.pos_rad);
    targets.vel_rad_s = std::to_array(out.vel_rad_s);
    return {};
  }

  std::span<const std::string> state_names() const override { return names_; }
  std::span<const double> state_values() const override { return values_; }

 private:
  Status fault_now(const std::string& what) {
    fault_ = Error{library_->info().name + ": " + what, library_->info().file.string()};
    return *fault_;
  }

  // Refusals of the command or input leave the controller running (the loop decides); an
  // internal error stops it.
  Status plugin_error(const char* call, int rc) {
    message_.back() = '\0';
    const std::string text = message_[0] != '\0' ? message_.data() : "(no message)";
    if (rc == WHEG_ERR_BAD_COMMAND)
      return Error{library_->info().name + " refused: " + text, "command"};
    if (rc == WHEG_ERR_BAD_INPUT)
      return Error{library_->info().name + " refused: " + text, "input"};
    return fault_now(std::string(call) + " failed (" + code_name(rc) + "): " + text);
  }

  std::shared_ptr<const PluginLibrary> library_;
  std::unique_ptr<KinematicsContext> kin_;
  void* instance_;
  std::vector<std::string> names_;
  std::vector<double> values_;
  std::array<char, 512> message_{};
  std::optional<Error> fault_;
};

}  // namespace

Expected<RobotFacts> robot_facts(const RobotDescription& robot) {
  RobotFacts f;
  f.half_track_m = robot.half_track_m();
  f.wheel_base_m = robot.wheel_base_m;
  f.height_min_m = 0.0;
  f.height_max_m = 1e9;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const WheelModule& w = robot.wheels[i];
    f.n_arcs[i] = w.n_arcs;
    f.tip_radius_m[i] = w.four_bar.tip_radius_m;
    const kin::HeightRange range = kin::height_range(w.four_bar, w.n_arcs);
    f.height_min_m = std::max(f.height_min_m, range.min_m);
    f.height_max_m = std::min(f.height_max_m, range.max_m);
    f.rolling_offset_rad[i] = kin::rolling_offset_rad(w.four_bar);
    f.rolling_radius_m[i] = w.four_bar.DA_m + w.four_bar.tip_radius_m;
  }
  if (!(f.height_max_m > f.height_min_m)) {
    return Error{"the wheels have no wheel-centre height in common", "wheels"};
  }
  return f;
}

Expected<std::unique_ptr<Controller>> create_controller(
    std::shared_ptr<const PluginLibrary> library, const RobotDescription& robot,
    const ParamValues& params) {
  const PluginInfo& info = library->info();
  const std::string file = info.file.string();
  std::vector<double> values;
  for (const ParamSpec& p : info.params) values.push_back(p.default_value);
  for (const auto& [name, value] : params) {
    // An init-capture: clang 14 cannot capture a structured binding.
    const auto it = std::find_if(info.params.begin(), info.params.end(),
                                 [&key = name](const ParamSpec& p) { return p.name == key; });
    if (it == info.params.end()) {
      std::string known;
      for (const ParamSpec& p : info.params) known += (known.empty() ? "" : ", ") + p.name;
      return Error{info.name + " has no parameter '" + name +
                       "' (parameters: " + (known.empty() ? "none" : known) + ")",
                   file};
    }
    if (!(std::isfinite(value) && value >= it->min_value && value <= it->max_value)) {
      char text[200];
      std::snprintf(text, sizeof text, "parameter %s = %g is out of range [%g, %g] %s",
                    name.c_str(), value, it->min_value, it->max_value, it->unit.c_str());
      return Error{info.name + ": " + text, file};
    }
    values[static_cast<std::size_t>(it - info.params.begin())] = value;
  }

  auto facts = robot_facts(robot);
  if (!facts) return facts.error();
  auto kin = std::make_unique<KinematicsContext>();
  kin->robot = robot;
  kin->facts = *facts;
  wheg_robot_facts& c = kin->c_facts;
  c.struct_size = sizeof(wheg_robot_facts);
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    c.n_arcs[i] = facts->n_arcs[i];
    c.tip_radius_m[i] = facts->tip_radius_m[i];
    c.rolling_offset_rad[i] = facts->rolling_offset_rad[i];
    c.rolling_radius_m[i] = facts->rolling_radius_m[i];
  }
  c.half_track_m = facts->half_track_m;
  c.wheel_base_m = facts->wheel_base_m;
  c.height_min_m = facts->height_min_m;
  c.height_max_m = facts->height_max_m;
  c.extension_context = kin.get();
  c.extension_for_height = &extension_callback;

  std::array<char, 512> message{};
  void* instance = nullptr;
  int rc = WHEG_ERR_INTERNAL;
  try {
    rc = library->table().create(&kin->c_facts, values.data(), values.size(), &instance,
                                 message.data(), message.size());
  } catch (...) {
    return Error{info.name + ": create let an exception escape", file};
  }
  message.back() = '\0';
  if (rc != WHEG_OK || instance == nullptr) {
    return Error{info.name + ": create failed (" + code_name(rc) + "): " + message.data(), file};
  }
  return std::unique_ptr<Controller>(
      new PluginController(std::move(library), std::move(kin), instance));
}

}  // namespace wheg::controllers
