// Example out-of-tree plugin: rolls on collapsed wheels at the differential-drive rate.
// Uses nothing but the installed <wheg/controller_plugin.hpp>. Built twice (CMakeLists.txt):
// as an ABI 2 plugin whose speed_scale changes live, and with WHEG_PLUGIN_ABI_VERSION=1 as
// a version 1 plugin (its table leaves set_params out).

#include <cmath>

#include <wheg/controller_plugin.hpp>

namespace {

const wheg_param_spec kParams[] = {
    {"speed_scale", "", "multiplies the commanded speed", 1.0, 0.0, 2.0},
};
const char* const kStates[] = {"phase_0_rad", "phase_1_rad", "phase_2_rad", "phase_3_rad"};

class ExampleRoll final : public wheg::plugin::ControllerBase {
 public:
  ExampleRoll(const wheg_robot_facts& robot, wheg::plugin::Params params)
      : robot_(robot), scale_(params[0]) {}

  int reset(std::uint64_t, const wheg_controller_input& state, wheg::plugin::Message&) override {
    for (int i = 0; i < WHEG_WHEEL_COUNT; ++i) theta_[i] = state.hub_pos_rad[2 * i];
    return WHEG_OK;
  }

  // ABI 2: a new speed_scale on the running instance; the wheel angles carry on.
  int set_params(wheg::plugin::Params params, wheg::plugin::Message&) {
    scale_ = params[0];
    return WHEG_OK;
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (!(in.dt_s > 0.0)) return msg.fail(WHEG_ERR_BAD_INPUT, "dt_s must be > 0");
    for (int i = 0; i < WHEG_WHEEL_COUNT; ++i) {
      const double turn = in.w_rad_s * robot_.half_track_m;
      const double speed = scale_ * (i % 2 == 0 ? in.v_m_s - turn : in.v_m_s + turn);
      const double rate = speed / robot_.rolling_radius_m[i];
      theta_[i] += rate * in.dt_s;
      out.pos_rad[2 * i] = theta_[i];
      out.pos_rad[2 * i + 1] = theta_[i] + robot_.rolling_offset_rad[i];
      out.vel_rad_s[2 * i] = rate;
      out.vel_rad_s[2 * i + 1] = rate;
      if (out.state_count > static_cast<size_t>(i)) out.state[i] = theta_[i];
    }
    return WHEG_OK;
  }

 private:
  wheg_robot_facts robot_;
  double scale_;
  double theta_[WHEG_WHEEL_COUNT] = {};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
#if WHEG_PLUGIN_ABI_VERSION == 1
  return wheg::plugin::table<ExampleRoll>("example_roll_v1", "out-of-tree example, ABI 1", kParams,
                                          kStates);
#else
  return wheg::plugin::table<ExampleRoll>("example_roll", "out-of-tree example: rolls on", kParams,
                                          kStates);
#endif
}
