// `hopf`: the modified Hopf network of eqs. 8-9 (after Liu et al.) with the phase bias and
// steering of eq. 7, and the decisions of facts.md 3.7-3.12. See docs/controllers.md.
//
//   [x_i y_i]' = [[a (mu^2 - r_i^2), -omega_i], [omega_i, a (mu^2 - r_i^2)]] [x_i y_i]
//                + k sum_j Rot(-psi_ij) [x_j y_j]       (rotated by -psi_ij: facts 3.9)
//   omega_i'  = k_omega (omega*_i - omega_i),  omega*_i = (N/2)(v -/+ w L1)/h
//   Psi_bias  = Psi_0 + beta Psi_ccw,  beta' = omega_right - omega_left
//   phi_i = atan2(y_i, x_i) (unwrapped),  theta_i = (2/N) phi_i + c_i
//   e_i   = X_i - R_i |x_i| / r_i          (eq. 9's "r_i - a_e/2 |x_i|", scaled to X and R)
//
// X_i and R_i come from the kinematics through the same critically damped filters as the
// Kuramoto amplitude and offset (a_r, a_x), which blends mode and height changes.

#include <array>
#include <cmath>

#include <wheg/controller_plugin.hpp>
#include <wheg/cpg/cpg.hpp>

namespace {

using namespace wheg::cpg;

// The model's own parameters (cpg_params adds the shared a_r, a_x, a_align, k_omega and
// max_step_s around them).
constexpr std::size_t kCoupling = model_param(0);
constexpr std::size_t kConvergence = model_param(1);
constexpr std::size_t kMu = model_param(2);

constexpr wheg_param_spec kModelParams[] = {
    {"coupling_k", "1/s", "inter-oscillator weight k_ij", 1.0, 0.0, 20.0},
    {"a", "1/s", "Hopf convergence gain a_i onto the limit cycle", 5.0, 0.1, 100.0},
    {"mu", "", "limit-cycle radius mu_i of the uncoupled oscillator", 1.0, 0.1, 10.0},
};
constexpr auto kParams = cpg_params(kModelParams);

constexpr const char* kModelStates[] = {
    "radius_0",     "radius_1",     "radius_2",      "radius_3",     "amp_0_rad",
    "amp_1_rad",    "amp_2_rad",    "amp_3_rad",     "offset_0_rad", "offset_1_rad",
    "offset_2_rad", "offset_3_rad", "turn_bias_rad",
};
constexpr auto kStateNames = cpg_state_names(kModelStates);

constexpr std::size_t kX = 0;
constexpr std::size_t kY = 4;
constexpr std::size_t kOmegaState = 8;
constexpr std::size_t kBeta = 12;
constexpr ShapeLayout kShape{13};
constexpr std::size_t kStateSize = 13 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class Hopf final : public CpgPlugin<Hopf> {
 public:
  Hopf(const wheg_robot_facts& robot, wheg::plugin::Params p) : CpgPlugin(robot, p) { apply(p); }

  // A new mu or a moves the limit cycle; the oscillators keep their (x, y) and relax onto it.
  void apply(const wheg::plugin::Params& p) {
    coupling_ = p[kCoupling];
    a_ = p[kConvergence];
    mu_ = p[kMu];
  }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    return restart(seed, state, kShape, y_, [&](const std::array<double, kWheels>& phase0) {
      for (std::size_t i = 0; i < kWheels; ++i) {
        y_[kX + i] = mu_ * std::cos(phase0[i]);
        y_[kY + i] = mu_ * std::sin(phase0[i]);
        phase_[i].reset(phase0[i]);
      }
    });
  }

  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message& msg) override {
    if (const int rc = map_.update(in, msg); rc != WHEG_OK) return rc;
    std::array<double, kWheels> omega_star{};
    const double fastest = commanded_rates(y_, kOmegaState, omega_star);
    const ShapeTargets targets = shape_targets(kShape, map_, 0.0, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    // The radial dynamics relax at about 2 a mu^2: keep a * step small as well.
    const double radial_rate = 2.0 * a_ * mu_ * mu_ + 3.0 * coupling_;
    const auto unwrap = [&] {
      for (std::size_t i = 0; i < kWheels; ++i)
        phase_[i].update(std::atan2(y_[kY + i], y_[kX + i]));
    };
    const double bound = fastest + 4.0 * coupling_ + 0.25 * radial_rate;
    if (const int rc = integrate(in.dt_s, bound, y_, f, unwrap, msg); rc) return rc;

    State d{};
    derivatives(omega_star, targets, y_, d);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y_[kX + i];
      const double yy = y_[kY + i];
      const double r2 = x * x + yy * yy;
      const double r = std::sqrt(r2);
      const double phi = phase_[i].value();
      const double phi_dot = r2 > 1e-18 ? (x * d[kY + i] - yy * d[kX + i]) / r2 : 0.0;
      // |x| / r = |cos phi|: the rectified oscillator output, peak 1 at phi = 0 (mod pi).
      const double cs = r > 1e-9 ? x / r : 1.0;
      const double sn = r > 1e-9 ? yy / r : 0.0;
      write_wheel(map_, kShape, y_, i, phi, phi_dot, std::fabs(cs),
                  -std::copysign(1.0, cs) * sn * phi_dot, out);
      write_common_state(out, kStateNames.size(), i, phi, phi_dot, y_[kOmegaState + i]);
      if (out.state_count >= kStateNames.size()) {
        out.state[12 + i] = r;
        out.state[16 + i] = y_[kShape.r(i)];
        out.state[20 + i] = y_[kShape.x(i)];
      }
    }
    if (out.state_count >= kStateNames.size()) out.state[24] = y_[kBeta];
    return WHEG_OK;
  }

 private:
  void derivatives(const std::array<double, kWheels>& omega_star, const ShapeTargets& targets,
                   const State& y, State& d) const {
    // Rot(-psi_ij) z_j = Rot(psi_i) Rot(-psi_j) z_j with psi_i = (pi/2) i + beta side_i, so
    // the coupling of oscillator i is Rot(psi_i) (W - w_i), w_j = Rot(-psi_j) z_j, W = sum w_j.
    // cos/sin of psi_j: beta's once, then exact quarter turns (one sin/cos pair per stage).
    const double cb = std::cos(y[kBeta]);
    const double sb = std::sin(y[kBeta]);
    std::array<double, kWheels> cp{}, sp{}, wx{}, wy{};
    double sum_x = 0.0;
    double sum_y = 0.0;
    for (std::size_t j = 0; j < kWheels; ++j) {
      const double c0 = side(j) == 0 ? 1.0 : cb;
      const double s0 = side(j) == 0 ? 0.0 : sb;
      switch (j % 4) {
        case 0:
          cp[j] = c0, sp[j] = s0;
          break;
        case 1:
          cp[j] = -s0, sp[j] = c0;
          break;
        case 2:
          cp[j] = -c0, sp[j] = -s0;
          break;
        default:
          cp[j] = s0, sp[j] = -c0;
          break;
      }
      const double x = y[kX + j];
      const double yy = y[kY + j];
      wx[j] = cp[j] * x + sp[j] * yy;
      wy[j] = -sp[j] * x + cp[j] * yy;
      sum_x += wx[j];
      sum_y += wy[j];
    }
    double omega_left = 0.0;
    double omega_right = 0.0;
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y[kX + i];
      const double yy = y[kY + i];
      const double omega = y[kOmegaState + i];
      const double g = a_ * (mu_ * mu_ - (x * x + yy * yy));
      const double ox = sum_x - wx[i];
      const double oy = sum_y - wy[i];
      const double sx = cp[i] * ox - sp[i] * oy;
      const double sy = sp[i] * ox + cp[i] * oy;
      d[kX + i] = g * x - omega * yy + coupling_ * sx;
      d[kY + i] = omega * x + g * yy + coupling_ * sy;
      d[kOmegaState + i] = common_.k_omega_1_s * (omega_star[i] - omega);
      (side(i) == 0 ? omega_left : omega_right) += 0.5 * omega;
    }
    d[kBeta] = omega_right - omega_left;
    shape_derivatives(kShape, common_.shape, targets, y, d);
  }

  double coupling_ = 1.0;
  double a_ = 5.0;
  double mu_ = 1.0;
  State y_{};
  std::array<PhaseUnwrapper, kWheels> phase_{};
};

}  // namespace

WHEG_CONTROLLER_ENTRY() {
  return wheg::plugin::table<Hopf>(
      "hopf",
      "modified Hopf CPG of eqs. 8-9 with the Kuramoto network's phase bias and differential "
      "steering",
      kParams, kStateNames);
}
