#pragma once
// A partial `physics` object: the keys of a scene's physics (docs/scenes.md), each optional,
// with the same ranges. Scenes read theirs through it; a convergence study lays one over
// each scene's own physics to make a model variant.

#include <optional>

#include <wheg/engine/scene.hpp>
#include <wheg/robot/json_reader.hpp>

namespace wheg::engine {

struct PhysicsOverride {
  std::optional<double> step_s;
  std::optional<double> gravity_m_s2;
  std::optional<double> erp;
  std::optional<double> cfm;
  std::optional<AxleModel> axle;
  std::optional<double> axle_stiffness_n_m;
  std::optional<double> axle_damping_n_s_m;
  std::optional<double> axle_tilt_stiffness_nm_rad;
  std::optional<double> axle_tilt_damping_nm_s_rad;
  bool operator==(const PhysicsOverride&) const = default;

  // `base` with every key that is set replaced.
  PhysicsParams applied_to(PhysicsParams base) const;
};

// Reads the keys present in `r` (errors name the JSON path and the range); leaves unknown
// keys for the caller to reject.
PhysicsOverride read_physics_override(JsonReader& r);

}  // namespace wheg::engine
