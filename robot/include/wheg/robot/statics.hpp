#pragma once
// Section II-B: quasi-static hub torques for a single force on the tip centre P.
// Sign convention: torques are what the tip force exerts on each hub about the axle,
// counter-clockwise positive in the wheel-plane frame; the motors must supply the negative.
// Check: outer + inner = (DP x F_P)_z (facts.md 3.5).

#include <wheg/core/expected.hpp>
#include <wheg/robot/four_bar.hpp>

namespace wheg::kin {

struct HubTorques {
  double outer_nm = 0.0;        // on the outer hub (or outer shaft, through the ring)
  double inner_nm = 0.0;        // on the inner hub / carrier (or the sun shaft)
  double link_tension_n = 0.0;  // F_L along B->C, positive pulling
};

// At the four-bar's own hubs (outer hub and inner hub or planet carrier). The arc's moment
// balance about A is AB x (F_L l) + AP x F_P = 0 (the paper's sign is wrong). Equal to the
// virtual work of F_P: tau = F_P . dP/dphi with the other hub held. Error when the tip is
// outside the working range or at the dead point (reach_min: AB and the link aligned, F_L
// unbounded).
Expected<HubTorques> hub_torques(const FourBar& fb, Vec2 tip_m, Vec2 force_n);

// Through the planetary stage: carrier torque splits N_R/(N_R+N_S) onto the ring (outer
// shaft) and N_S/(N_R+N_S) onto the sun (inner shaft). Identity when no stage is present.
HubTorques through_planetary(const HubTorques& at_hubs, const Planetary& planetary);

}  // namespace wheg::kin
