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

enum Param : std::size_t {
  kAr,
  kAx,
  kAlign,
  kOmega,
  kCoupling,
  kConvergence,
  kMu,
  kMaxStep,
  kParamCount
};

const wheg_param_spec kParams[] = {
    {"a_r", "1/s", "convergence gain of the extension amplitude towards R", 20.0, 0.1, 200.0},
    {"a_x", "1/s", "convergence gain of the extension offset towards X", 20.0, 0.1, 200.0},
    {"a_align", "1/s", "gain of the phase alignment c_i (start-up from the measured hubs, new h)",
     4.0, 0.1, 200.0},
    {"k_omega", "1/s", "frequency filter gain: omega' = k_omega (omega* - omega)", 5.0, 0.1, 100.0},
    {"coupling_k", "1/s", "inter-oscillator weight k_ij", 1.0, 0.0, 20.0},
    {"a", "1/s", "Hopf convergence gain a_i onto the limit cycle", 5.0, 0.1, 100.0},
    {"mu", "", "limit-cycle radius mu_i of the uncoupled oscillator", 1.0, 0.1, 10.0},
    {"max_step_s", "s", "longest integrator substep (RK4)", 0.01, 1e-4, 0.05},
};
static_assert(std::size(kParams) == kParamCount);

const char* const kStateNames[] = {
    "phase_0_rad",   "phase_1_rad",   "phase_2_rad",  "phase_3_rad",   "freq_0_rad_s",
    "freq_1_rad_s",  "freq_2_rad_s",  "freq_3_rad_s", "omega_0_rad_s", "omega_1_rad_s",
    "omega_2_rad_s", "omega_3_rad_s", "radius_0",     "radius_1",      "radius_2",
    "radius_3",      "amp_0_rad",     "amp_1_rad",    "amp_2_rad",     "amp_3_rad",
    "offset_0_rad",  "offset_1_rad",  "offset_2_rad", "offset_3_rad",  "turn_bias_rad",
};

constexpr std::size_t kX = 0;
constexpr std::size_t kY = 4;
constexpr std::size_t kOmegaState = 8;
constexpr std::size_t kBeta = 12;
constexpr ShapeLayout kShape{13};
constexpr std::size_t kStateSize = 13 + ShapeLayout::kSize;
using State = std::array<double, kStateSize>;

class Hopf final : public wheg::plugin::ControllerBase {
 public:
  Hopf(const wheg_robot_facts& robot, wheg::plugin::Params p) : map_((check_robot(robot), robot)) {
    gains_ = {p[kAr], p[kAx], p[kAlign]};
    k_omega_ = p[kOmega];
    coupling_ = p[kCoupling];
    a_ = p[kConvergence];
    mu_ = p[kMu];
    max_step_s_ = p[kMaxStep];
  }

  int reset(std::uint64_t seed, const wheg_controller_input& state,
            wheg::plugin::Message&) override {
    const auto phase0 = random_phases(seed);
    y_.fill(0.0);
    for (std::size_t i = 0; i < kWheels; ++i) {
      y_[kX + i] = mu_ * std::cos(phase0[i]);
      y_[kY + i] = mu_ * std::sin(phase0[i]);
      phase_[i].reset(phase0[i]);
    }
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
    const ShapeTargets targets = shape_targets(kShape, map_, 0.0, y_);
    const auto f = [&](const State& y, State& d) { derivatives(omega_star, targets, y, d); };
    // The radial dynamics relax at about 2 a mu^2: keep a * step small as well.
    const double radial_rate = 2.0 * a_ * mu_ * mu_ + 3.0 * coupling_;
    const int n = substeps(in.dt_s, max_step_s_, fastest + 4.0 * coupling_ + 0.25 * radial_rate);
    const double h = in.dt_s / n;
    for (int s = 0; s < n; ++s) {
      rk4_step(y_, h, f);
      for (std::size_t i = 0; i < kWheels; ++i)
        phase_[i].update(std::atan2(y_[kY + i], y_[kX + i]));
    }
    if (!all_finite(y_)) {
      return msg.fail(WHEG_ERR_INTERNAL, "oscillator state became non-finite");
    }

    State d{};
    derivatives(omega_star, targets, y_, d);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double x = y_[kX + i];
      const double yy = y_[kY + i];
      const double r2 = x * x + yy * yy;
      const double r = std::sqrt(r2);
      const double phi = phase_[i].value();
      const double phi_dot = r2 > 1e-18 ? (x * d[kY + i] - yy * d[kX + i]) / r2 : 0.0;
      const double k = map_.theta_per_phase(i);
      const double theta = k * phi + y_[kShape.c(i)];
      const double theta_dot = k * phi_dot + y_[kShape.c_dot(i)];
      // |x| / r = |cos phi|: the rectified oscillator output, peak 1 at phi = 0 (mod pi).
      const double cs = r > 1e-9 ? x / r : 1.0;
      const double sn = r > 1e-9 ? yy / r : 0.0;
      const double amp = y_[kShape.r(i)];
      const double e = y_[kShape.x(i)] - amp * std::fabs(cs);
      const double e_dot = y_[kShape.x_dot(i)] - y_[kShape.r_dot(i)] * std::fabs(cs) +
                           amp * std::copysign(1.0, cs) * sn * phi_dot;
      out.pos_rad[outer_hub(i)] = theta;
      out.pos_rad[inner_hub(i)] = theta + e;
      out.vel_rad_s[outer_hub(i)] = theta_dot;
      out.vel_rad_s[inner_hub(i)] = theta_dot + e_dot;
      if (out.state_count >= std::size(kStateNames)) {
        out.state[i] = phi;
        out.state[4 + i] = phi_dot;
        out.state[8 + i] = y_[kOmegaState + i];
        out.state[12 + i] = r;
        out.state[16 + i] = amp;
        out.state[20 + i] = y_[kShape.x(i)];
      }
    }
    if (out.state_count >= std::size(kStateNames)) out.state[24] = y_[kBeta];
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
      d[kOmegaState + i] = k_omega_ * (omega_star[i] - omega);
      (side(i) == 0 ? omega_left : omega_right) += 0.5 * omega;
    }
    d[kBeta] = omega_right - omega_left;
    shape_derivatives(kShape, gains_, targets, y, d);
  }

  CommandMap map_;
  ShapeGains gains_;
  double k_omega_ = 5.0;
  double coupling_ = 1.0;
  double a_ = 5.0;
  double mu_ = 1.0;
  double max_step_s_ = 0.01;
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
