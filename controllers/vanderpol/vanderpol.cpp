// `vanderpol`: the coupled Van der Pol network of eqs. 10-11 (after Liu et al.) with K_walk
// and the paper's fixed parameters p^2 = 2, a = 1.5, omega^2 = 5. See docs/controllers.md.
//
//   x_i' = s_i y_i
//   y_i' = s_i (a (p^2 - x_i^2) y_i - omega^2 x_ai),   x_ai = x_i + k_walk sum_j x_j
//   phi_i = -atan2(y_i, x_i) (unwrapped; the atan2 phase runs backwards, facts 3.11)
//   theta_i = (2/N) phi_i + c_i,  e_i = X_i - R_i |x_i| / (2 p^2)        (eq. 11, clamped)
//
// s_i is a time scale: with follow_speed = 1 the paper's oscillator (whose waveform the
// authors tuned against the kinematics) runs at s_i = omega_i / omega with omega_i filtered
// towards omega* = (N/2) v / h, so the wheels follow the commanded speed; the emergent
// frequency of the coupled network is not exactly omega, so neither is the wheel rate
// exactly v / h (docs/controllers.md gives the measured ratio). follow_speed = 0 runs the
// paper's fixed-frequency oscillator whatever v is.
//
// Straight lines only, as in the paper: K_walk cannot hold the phase differences that
// turning needs, so w != 0 is refused; so is v < 0 (the limit cycle is unstable in reverse
// time, so the network cannot simply run backwards).

#include <array>
#include <cmath>

#include <wheg/controller_plugin.hpp>
#include <wheg/cpg/cpg.hpp>

namespace {

using namespace wheg::cpg;

// The model's own parameters (cpg_params adds the shared a_r, a_x, a_align, k_omega and
// max_step_s around them; k_omega filters the frequency behind the time scale).
constexpr std::size_t kWalk = model_param(0);
constexpr std::size_t kPSq = model_param(1);
constexpr std::size_t kA = model_param(2);
constexpr std::size_t kOmegaSq = model_param(3);
constexpr std::size_t kFollow = model_param(4);

constexpr wheg_param_spec kModelParams[] = {
    {"k_walk", "", "off-diagonal entry of K_walk (paper: -0.2)", -0.2, -1.0, 1.0},
    {"p_sq", "", "p_i^2 (paper: 2.0)", 2.0, 0.1, 10.0},
    {"a", "", "a_i (paper: 1.5)", 1.5, 0.01, 10.0},
    {"omega_sq", "", "omega_i^2 (paper: 5.0)", 5.0, 0.1, 100.0},
    {"follow_speed", "",
     "1: time-scale the oscillator by omega*/omega so the wheels follow v; 0: fixed frequency", 1.0,
     0.0, 1.0},
};
constexpr auto kParams = cpg_params(kModelParams);

constexpr const char* kModelStates[] = {
    "x_0", "x_1", "x_2", "x_3", "y_0", "y_1", "y_2", "y_3", "time_scale",
};
constexpr auto kStateNames = cpg_state_names(kModelStates);

constexpr std::size_t kX = 0;
constexpr std::size_t kY = 4;
constexpr std::size_t kOmegaState = 8;
constexpr ShapeLayout kShape{12};
constexpr std::size_t kStateSize = 12 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class VanDerPol final : public CpgPlugin<VanDerPol> {
 public:
  VanDerPol(const wheg_robot_facts& robot, wheg::plugin::Params p) : CpgPlugin(robot, p) {
    apply(p);
  }

  void apply(const wheg::plugin::Params& p) {
    k_walk_ = p[kWalk];
    p_sq_ = p[kPSq];
    a_ = p[kA];
    omega_sq_ = p[kOmegaSq];
    follow_speed_ = p[kFollow] >= 0.5;
  }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    return restart(seed, state, kShape, y_, [&](const std::array<double, kWheels>& phase0) {
      // Near the limit cycle (|x| about 2p) at the drawn phase: phi = -atan2(y, x).
      const double radius = 2.0 * std::sqrt(p_sq_);
      for (std::size_t i = 0; i < kWheels; ++i) {
        y_[kX + i] = radius * std::cos(phase0[i]);
        y_[kY + i] = -radius * std::sin(phase0[i]);
        phase_[i].reset(phase0[i]);
      }
    });
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (in.w_rad_s != 0.0) {
      return msg.fail(WHEG_ERR_BAD_COMMAND,
                      "vanderpol drives straight lines only: w_rad_s = %g refused (K_walk "
                      "cannot hold turning phase offsets; use kuramoto or hopf to turn)",
                      in.w_rad_s);
    }
    if (in.v_m_s < 0.0) {
      return msg.fail(WHEG_ERR_BAD_COMMAND,
                      "vanderpol drives forward only: v_m_s = %g refused (its limit cycle "
                      "cannot run backwards)",
                      in.v_m_s);
    }
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> omega_star{};
    const double fastest_scale =
        std::fmax(1.0, commanded_rates(y_, kOmegaState, omega_star) / omega0());
    const ShapeTargets targets = shape_targets(kShape, map_, 0.0, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    // In oscillator time the relaxation needs steps well under 1/(a p^2): scale the step.
    const double stiffness = fastest_scale * (omega0() + a_ * p_sq_);
    const auto unwrap = [&] {
      for (std::size_t i = 0; i < kWheels; ++i)
        phase_[i].update(-std::atan2(y_[kY + i], y_[kX + i]));
    };
    if (const int rc = integrate(in.dt_s, stiffness, y_, f, unwrap, msg); rc) return rc;

    State d{};
    derivatives(omega_star, targets, y_, d);
    const double shape_scale = 1.0 / (2.0 * p_sq_);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y_[kX + i];
      const double yy = y_[kY + i];
      const double r2 = x * x + yy * yy;
      const double phi = phase_[i].value();
      const double phi_dot = r2 > 1e-18 ? -(x * d[kY + i] - yy * d[kX + i]) / r2 : 0.0;
      // eq. 11's |x| / (2 p^2), clamped at 1.
      const double raw = std::fabs(x) * shape_scale;
      const double shape = std::fmin(raw, 1.0);
      const double shape_dot = raw < 1.0 ? std::copysign(1.0, x) * d[kX + i] * shape_scale : 0.0;
      write_wheel(map_, kShape, y_, i, phi, phi_dot, shape, shape_dot, out);
      write_common_state(out, kStateNames.size(), i, phi, phi_dot, y_[kOmegaState + i]);
      if (out.state_count >= kStateNames.size()) {
        out.state[12 + i] = x;
        out.state[16 + i] = yy;
      }
    }
    if (out.state_count >= kStateNames.size()) out.state[20] = time_scale(y_, 0);
    return WHEG_OK;
  }

 private:
  double omega0() const { return std::sqrt(omega_sq_); }
  double time_scale(const State& y, std::size_t i) const {
    return follow_speed_ ? y[kOmegaState + i] / omega0() : 1.0;
  }

  void derivatives(const std::array<double, kWheels>& omega_star, const ShapeTargets& targets,
                   const State& y, State& d) const {
    double x_sum = 0.0;
    for (std::size_t j = 0; j < kWheels; ++j) x_sum += y[kX + j];
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y[kX + i];
      const double yy = y[kY + i];
      const double x_a = x + k_walk_ * (x_sum - x);
      const double s = time_scale(y, i);
      d[kX + i] = s * yy;
      d[kY + i] = s * (a_ * (p_sq_ - x * x) * yy - omega_sq_ * x_a);
      d[kOmegaState + i] = common_.k_omega_1_s * (omega_star[i] - y[kOmegaState + i]);
    }
    shape_derivatives(kShape, common_.shape, targets, y, d);
  }

  double k_walk_ = -0.2;
  double p_sq_ = 2.0;
  double a_ = 1.5;
  double omega_sq_ = 5.0;
  bool follow_speed_ = true;
  State y_{};
  std::array<PhaseUnwrapper, kWheels> phase_{};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
  return wheg::plugin::table<VanDerPol>(
      "vanderpol",
      "coupled Van der Pol CPG of eqs. 10-11 with K_walk (p^2 = 2, a = 1.5, omega^2 = 5); "
      "straight lines only",
      kParams, kStateNames);
}
