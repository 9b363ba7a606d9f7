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

// The model's own parameters (cpg_params adds the shared a_r, a_x, a_align, k_omega and
// max_step_s around them).
constexpr std::size_t kCoupling = model_param(0);

constexpr wheg_param_spec kModelParams[] = {
    {"coupling_k", "1/(rad s)",
     "inter-oscillator weight k_ij (paper: 1), times the amplitude |r_j|", 1.0, 0.0, 20.0},
};
constexpr auto kParams = cpg_params(kModelParams);

constexpr const char* kModelStates[] = {
    "amp_0_rad",    "amp_1_rad",    "amp_2_rad",     "amp_3_rad",   "offset_0_rad",
    "offset_1_rad", "offset_2_rad", "offset_3_rad",  "align_0_rad", "align_1_rad",
    "align_2_rad",  "align_3_rad",  "turn_bias_rad",
};
constexpr auto kStateNames = cpg_state_names(kModelStates);

// State vector layout.
constexpr std::size_t kPhi = 0;
constexpr std::size_t kOmegaState = 4;
constexpr std::size_t kBeta = 8;
constexpr ShapeLayout kShape{9};
constexpr std::size_t kStateSize = 9 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class Kuramoto final : public CpgPlugin<Kuramoto> {
 public:
  Kuramoto(const wheg_robot_facts& robot, wheg::plugin::Params p) : CpgPlugin(robot, p) {
    apply(p);
  }

  void apply(const wheg::plugin::Params& p) { coupling_ = p[kCoupling]; }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    return restart(seed, state, kShape, y_, [&](const std::array<double, kWheels>& phase0) {
      for (std::size_t i = 0; i < kWheels; ++i) y_[kPhi + i] = phase0[i];
    });
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> omega_star{};
    const double fastest = commanded_rates(y_, kOmegaState, omega_star);
    const ShapeTargets targets = shape_targets(kShape, map_, 0.5 * kPi, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    if (const int rc = integrate(
            in.dt_s, fastest + 4.0 * coupling_, y_, f, [] {}, msg);
        rc) {
      return rc;
    }

    State d{};
    derivatives(omega_star, targets, y_, d);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double phi = y_[kPhi + i];
      const double phi_dot = d[kPhi + i];
      const double sn = std::sin(phi);
      const double cs = std::cos(phi);
      // |sin phi|, peak 1 at phi = pi/2 (mod pi).
      write_wheel(map_, kShape, y_, i, phi, phi_dot, std::fabs(sn),
                  std::copysign(1.0, sn) * cs * phi_dot, out);
      write_common_state(out, kStateNames.size(), i, phi, phi_dot, y_[kOmegaState + i]);
      if (out.state_count >= kStateNames.size()) {
        out.state[12 + i] = y_[kShape.r(i)];
        out.state[16 + i] = y_[kShape.x(i)];
        out.state[20 + i] = y_[kShape.c(i)];
      }
    }
    if (out.state_count >= kStateNames.size()) out.state[24] = y_[kBeta];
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
      d[kOmegaState + i] = common_.k_omega_1_s * (omega_star[i] - y[kOmegaState + i]);
      (side(i) == 0 ? omega_left : omega_right) += 0.5 * y[kOmegaState + i];
    }
    d[kBeta] = omega_right - omega_left;
    shape_derivatives(kShape, common_.shape, targets, y, d);
  }

  double coupling_ = 1.0;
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
