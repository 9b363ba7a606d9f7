// `kuramoto`: the modified Kuramoto network of eqs. 5-7 (after Crespi and Ijspeert) with
// the decisions of facts.md 3.6-3.12. See docs/controllers.md for the equations as built.
//
//   phi_i'   = omega_i + k sum_j |r_j| sin(phi_j - phi_i - psi_ij)
//   omega_i' = k_omega (omega*_i - omega_i),  omega*_i = (N/2)(v -/+ w L1)/h   (facts 3.7)
//   r_i''    = a_r (a_r/4 (R_i - r_i) - r_i'),  x_i'' = a_x (a_x/4 (X_i - x_i) - x_i')
//   Psi_bias = Psi_0 + beta Psi_ccw,  beta' = omega_right - omega_left          (facts 3.8)
//   theta_i  = (2/N) phi_i + c_i,  e_i = x_i - r_i |sin phi_i|                  (eq. 6)
//
// R_i = X_i - offset_below is signed (negative on the linkage branch in use), so the
// coupling weight uses |r_j|, the amplitude as a magnitude. c_i aligns the rectified sine
// so that minimum extension falls when a tip is straight below (facts 3.10).

#include <array>
#include <cmath>

#include <wheg/controller_plugin.hpp>
#include <wheg/cpg/cpg.hpp>

namespace {

using namespace wheg::cpg;

enum Param : std::size_t { kAr, kAx, kAlign, kOmega, kCoupling, kMaxStep, kParamCount };

const wheg_param_spec kParams[] = {
    {"a_r", "1/s", "amplitude convergence gain of eq. 5 (Crespi and Ijspeert: 20)", 20.0, 0.1,
     200.0},
    {"a_x", "1/s", "offset convergence gain of eq. 5", 20.0, 0.1, 200.0},
    {"a_align", "1/s", "gain of the phase alignment c_i (start-up from the measured hubs, new h)",
     4.0, 0.1, 200.0},
    {"k_omega", "1/s", "frequency filter gain: omega' = k_omega (omega* - omega)", 5.0, 0.1, 100.0},
    {"coupling_k", "1/(rad s)",
     "inter-oscillator weight k_ij (paper: 1), times the amplitude |r_j|", 1.0, 0.0, 20.0},
    {"max_step_s", "s", "longest integrator substep (RK4)", 0.01, 1e-4, 0.05},
};
static_assert(std::size(kParams) == kParamCount);

const char* const kStateNames[] = {
    "phase_0_rad",   "phase_1_rad",   "phase_2_rad",  "phase_3_rad",   "freq_0_rad_s",
    "freq_1_rad_s",  "freq_2_rad_s",  "freq_3_rad_s", "omega_0_rad_s", "omega_1_rad_s",
    "omega_2_rad_s", "omega_3_rad_s", "amp_0_rad",    "amp_1_rad",     "amp_2_rad",
    "amp_3_rad",     "offset_0_rad",  "offset_1_rad", "offset_2_rad",  "offset_3_rad",
    "align_0_rad",   "align_1_rad",   "align_2_rad",  "align_3_rad",   "turn_bias_rad",
};

// State vector layout.
constexpr std::size_t kPhi = 0;
constexpr std::size_t kOmegaState = 4;
constexpr std::size_t kBeta = 8;
constexpr ShapeLayout kShape{9};
constexpr std::size_t kStateSize = 9 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class Kuramoto final : public wheg::plugin::ControllerBase {
 public:
  Kuramoto(const wheg_robot_facts& robot, wheg::plugin::Params p)
      : map_((check_robot(robot), robot)) {
    gains_ = {p[kAr], p[kAx], p[kAlign]};
    k_omega_ = p[kOmega];
    coupling_ = p[kCoupling];
    max_step_s_ = p[kMaxStep];
  }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    const auto phase0 = random_phases(seed);
    y_.fill(0.0);
    for (std::size_t i = 0; i < kWheels; ++i) y_[kPhi + i] = phase0[i];
    shape_reset(kShape, map_, state, phase0, y_);
    map_.invalidate();
    return WHEG_OK;
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> omega_star{};
    double fastest = 0.0;
    for (std::size_t i = 0; i < kWheels; ++i) {
      omega_star[i] = map_.wheel(i).omega_star_rad_s;
      fastest = std::fmax(fastest, std::fabs(omega_star[i]));
      fastest = std::fmax(fastest, std::fabs(y_[kOmegaState + i]));
    }
    const ShapeTargets targets = shape_targets(kShape, map_, 0.5 * kPi, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    const int n = substeps(in.dt_s, max_step_s_, fastest + 4.0 * coupling_);
    const double h = in.dt_s / n;
    for (int s = 0; s < n; ++s) rk4_step(y_, h, f);
    if (!all_finite(y_)) {
      return msg.fail(WHEG_ERR_INTERNAL, "oscillator state became non-finite");
    }

    State d{};
    derivatives(omega_star, targets, y_, d);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double phi = y_[kPhi + i];
      const double phi_dot = d[kPhi + i];
      const double k = map_.theta_per_phase(i);
      const double theta = k * phi + y_[kShape.c(i)];
      const double theta_dot = k * phi_dot + y_[kShape.c_dot(i)];
      const double sn = std::sin(phi);
      const double cs = std::cos(phi);
      const double r = y_[kShape.r(i)];
      const double e = y_[kShape.x(i)] - r * std::fabs(sn);
      const double e_dot = y_[kShape.x_dot(i)] - y_[kShape.r_dot(i)] * std::fabs(sn) -
                           r * std::copysign(1.0, sn) * cs * phi_dot;
      out.pos_rad[outer_hub(i)] = theta;
      out.pos_rad[inner_hub(i)] = theta + e;
      out.vel_rad_s[outer_hub(i)] = theta_dot;
      out.vel_rad_s[inner_hub(i)] = theta_dot + e_dot;
      if (out.state_count >= std::size(kStateNames)) {
        out.state[i] = phi;
        out.state[4 + i] = phi_dot;
        out.state[8 + i] = y_[kOmegaState + i];
        out.state[12 + i] = r;
        out.state[16 + i] = y_[kShape.x(i)];
        out.state[20 + i] = y_[kShape.c(i)];
      }
    }
    if (out.state_count >= std::size(kStateNames)) out.state[24] = y_[kBeta];
    return WHEG_OK;
  }

 private:
  void derivatives(const std::array<double, kWheels>& omega_star, const ShapeTargets& targets,
                   const State& y, State& d) const {
    // Psi_bias(i,j) = psi_j - psi_i with psi_i = (pi/2) i + beta side_i: the quarter-cycle
    // matrix plus beta Psi_ccw (facts 3.8). sin(u_j - u_i) with u = phi - psi, expanded so
    // that each tick costs four sin/cos pairs instead of twelve sines.
    std::array<double, kWheels> su{}, cu{};
    double s_sum = 0.0;
    double c_sum = 0.0;
    for (std::size_t j = 0; j < kWheels; ++j) {
      const double psi = 0.5 * kPi * static_cast<double>(j) + y[kBeta] * side(j);
      const double u = y[kPhi + j] - psi;
      su[j] = std::sin(u);
      cu[j] = std::cos(u);
      const double weight = std::fabs(y[kShape.r(j)]);
      s_sum += weight * su[j];
      c_sum += weight * cu[j];
    }
    double omega_left = 0.0;
    double omega_right = 0.0;
    for (std::size_t i = 0; i < kWheels; ++i) {
      // The j = i term of the sums is |r_i| sin(0) = 0, so the full sums can be used.
      d[kPhi + i] = y[kOmegaState + i] + coupling_ * (cu[i] * s_sum - su[i] * c_sum);
      d[kOmegaState + i] = k_omega_ * (omega_star[i] - y[kOmegaState + i]);
      (side(i) == 0 ? omega_left : omega_right) += 0.5 * y[kOmegaState + i];
    }
    d[kBeta] = omega_right - omega_left;
    shape_derivatives(kShape, gains_, targets, y, d);
  }

  CommandMap map_;
  ShapeGains gains_;
  double k_omega_ = 5.0;
  double coupling_ = 1.0;
  double max_step_s_ = 0.01;
  State y_{};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
  return wheg::plugin::table<Kuramoto>(
      "kuramoto",
      "Kuramoto CPG of eqs. 5-7: phase, amplitude and offset dynamics, quarter-cycle phase "
      "bias, differential steering in the network",
      kParams, kStateNames);
}
