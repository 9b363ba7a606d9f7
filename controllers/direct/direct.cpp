// `direct`: the paper's direct-drive baseline. Every wheel turns at the differential-drive
// rate (v -/+ w L1) / h with a constant extension: legged mode holds X, the offset of
// maximum extension for h (the wheel centre is at h at the stance ends and higher in
// between, as Table III's mean height for direct drive shows); rolling mode holds the
// rolling offset and uses the collapsed wheel's rolling radius instead of h. Extension
// changes are blended by the critically damped filter of eq. 5 (gain a_x).

#include <array>
#include <cmath>

#include <wheg/controller_plugin.hpp>
#include <wheg/cpg/cpg.hpp>

namespace {

using namespace wheg::cpg;

enum Param : std::size_t { kAx, kParamCount };

const wheg_param_spec kParams[] = {
    {"a_x", "1/s", "convergence gain of the extension towards its target (blends changes)", 20.0,
     0.1, 200.0},
};
static_assert(std::size(kParams) == kParamCount);

// phase_i = (N/2) theta_i, the oscillator phase a CPG would have for the same wheel angle,
// so that phase offsets compare across controllers.
const char* const kStateNames[] = {
    "phase_0_rad",  "phase_1_rad",  "phase_2_rad",  "phase_3_rad",  "freq_0_rad_s", "freq_1_rad_s",
    "freq_2_rad_s", "freq_3_rad_s", "offset_0_rad", "offset_1_rad", "offset_2_rad", "offset_3_rad",
};

constexpr std::size_t kTheta = 0;
constexpr std::size_t kExt = 4;
constexpr std::size_t kExtDot = 8;
constexpr std::size_t kStateSize = 12;
using State = std::array<double, kStateSize>;

class Direct final : public wheg::plugin::ControllerBase {
 public:
  Direct(const wheg_robot_facts& robot, wheg::plugin::Params p)
      : map_((check_robot(robot), robot)), a_x_(p[kAx]) {}

  // A new a_x takes effect on the next tick; the wheel angles and extensions carry on.
  int set_params(wheg::plugin::Params p, wheg::plugin::Message&) {
    a_x_ = p[kAx];
    return WHEG_OK;
  }

  int reset(std::uint64_t, const wheg_controller_input& state, wheg::plugin::Message&) override {
    y_.fill(0.0);
    for (std::size_t i = 0; i < kWheels; ++i) {
      y_[kTheta + i] = state.hub_pos_rad[outer_hub(i)];
      y_[kExt + i] = state.hub_pos_rad[inner_hub(i)] - state.hub_pos_rad[outer_hub(i)];
    }
    map_.invalidate();
    return WHEG_OK;
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> rate{};
    std::array<double, kWheels> ext_target{};
    for (std::size_t i = 0; i < kWheels; ++i) {
      rate[i] = map_.wheel(i).wheel_rate_rad_s;
      ext_target[i] = map_.wheel(i).ext_offset_rad;
    }
    const auto f = [&](const State& y, State& d) {
      for (std::size_t i = 0; i < kWheels; ++i) {
        d[kTheta + i] = rate[i];
        d[kExt + i] = y[kExtDot + i];
        d[kExtDot + i] = critical_accel(a_x_, ext_target[i], y[kExt + i], y[kExtDot + i]);
      }
    };
    const int n = substeps(in.dt_s, 0.01, 0.0);
    const double h = in.dt_s / n;
    for (int s = 0; s < n; ++s) rk4_step(y_, h, f);
    if (!all_finite(y_)) return msg.fail(WHEG_ERR_INTERNAL, "state became non-finite");

    for (std::size_t i = 0; i < kWheels; ++i) {
      const double theta = y_[kTheta + i];
      out.pos_rad[outer_hub(i)] = theta;
      out.pos_rad[inner_hub(i)] = theta + y_[kExt + i];
      out.vel_rad_s[outer_hub(i)] = rate[i];
      out.vel_rad_s[inner_hub(i)] = rate[i] + y_[kExtDot + i];
      if (out.state_count >= std::size(kStateNames)) {
        const double per_theta = 0.5 * map_.robot().n_arcs[i];
        out.state[i] = per_theta * theta;
        out.state[4 + i] = per_theta * rate[i];
        out.state[8 + i] = y_[kExt + i];
      }
    }
    return WHEG_OK;
  }

 private:
  CommandMap map_;
  double a_x_;
  State y_{};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
  return wheg::plugin::table<Direct>(
      "direct",
      "direct-drive baseline: differential-drive wheel rates, constant extension (X legged, "
      "collapsed rolling)",
      kParams, kStateNames);
}
