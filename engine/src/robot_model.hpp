#pragma once
// The robot inside an ODE world (engine-internal). Two fidelities implement it:
// articulated_model.cpp and reduced_model.cpp.

#include <ode/ode.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/core/robot_state.hpp>
#include <wheg/engine/drivetrain.hpp>
#include <wheg/engine/scene.hpp>
#include <wheg/engine/world.hpp>
#include <wheg/robot/part_shapes.hpp>
#include <wheg/robot/robot_description.hpp>

#include "wheel_geometry.hpp"

namespace wheg::engine::detail {

// Who owns a geom, for the collision callback (dGeomSetData points at one of these).
struct GeomTag {
  enum class Kind { chassis, arc, ground, obstacle };
  Kind kind = Kind::obstacle;
  int wheel = -1;
  int arc = -1;
  int arc_index = -1;  // wheel * n_arcs + arc
  double friction = -1.0;
};

// One contact joint of the last step.
struct ContactRecord {
  int arc_index = -1;  // -1: the chassis
  dBodyID body = nullptr;
  Vec3 p_world_m{0.0, 0.0, 0.0};
  dJointFeedback* feedback = nullptr;
};

struct ModelSetup {
  dWorldID world = nullptr;
  dSpaceID space = nullptr;  // robot geoms go here
  const RobotDescription* robot = nullptr;
  const Drivetrain* drivetrain = nullptr;
  Vec3 p_world_chassis_m{0.0, 0.0, 0.0};
  Quat q_world_chassis{1.0, 0.0, 0.0, 0.0};
  std::array<kin::HubAngles, kWheelCount> hubs{};  // at start
  std::array<ArcTemplate, kWheelCount> arcs{};
  double step_s = 0.001;
  PhysicsParams physics{};
};

class RobotModel {
 public:
  virtual ~RobotModel() = default;

  // Generalized hub torques on (phi_O, phi_I) of each wheel for the coming step.
  virtual void apply_hub_torques(const std::array<double, kHubCount>& q_hub_nm) = 0;
  // Last call before collision (the reduced model moves its arc shapes here).
  virtual void before_collide() {}
  // After dWorldStep, with the contacts of the step.
  virtual void after_step(const std::vector<ContactRecord>& contacts) = 0;
  virtual double loop_error_m() const = 0;
  // Largest gap between an outer hub and its seat on the chassis: the hinge's joint error,
  // or the bushing's deflection.
  virtual double axle_error_m() const = 0;
  // Below the bump stop [m]; 0 without a suspension.
  virtual double suspension_travel_m(std::size_t /*wheel*/) const { return 0.0; }
  virtual void part_poses(std::vector<Pose>& out) const = 0;

  dBodyID chassis() const { return chassis_; }
  const std::array<HubState, kHubCount>& hubs() const { return hubs_; }
  const std::vector<RobotPart>& parts() const { return parts_; }
  int arc_count() const { return static_cast<int>(arc_contact_count_); }

  // Empty when every body is finite and sane, else what is wrong and with which body.
  std::string check_bodies() const;

 protected:
  // Chassis body and box.
  void build_chassis(const ModelSetup& setup);
  // The parts list, with each arc's capsules (wheel-major) in its part frame.
  void set_parts(const RobotDescription& robot,
                 const std::array<std::vector<std::vector<PartShape>>, kWheelCount>& arc_shapes);
  GeomTag* new_tag(GeomTag tag);
  void register_body(dBodyID body, std::string name) { bodies_.push_back({body, std::move(name)}); }
  // The chassis-frame wheel centre -> world.
  Vec3 world_point(const ModelSetup& setup, const Vec3& p_chassis_m) const;
  // The wheel axles' direction (the chassis' +y) in the world at the start.
  static Vec3 start_axle_world(const ModelSetup& setup);
  // A body at `p_world_m`, turned as the chassis at the start.
  static void place_at_start(dBodyID body, const ModelSetup& setup, const Vec3& p_world_m);

  dBodyID chassis_ = nullptr;
  std::array<HubState, kHubCount> hubs_{};
  std::vector<RobotPart> parts_;
  std::size_t arc_contact_count_ = 0;

 private:
  std::vector<std::pair<dBodyID, std::string>> bodies_;
  std::vector<std::unique_ptr<GeomTag>> tags_;
};

// Unwraps a hinge angle read in (-pi, pi] into a continuous angle.
class AngleUnwrap {
 public:
  double update(double raw_rad);
  double value() const { return value_; }

 private:
  double last_raw_ = 0.0;
  double value_ = 0.0;
};

Expected<std::unique_ptr<RobotModel>> make_articulated_model(const ModelSetup& setup);
Expected<std::unique_ptr<RobotModel>> make_reduced_model(const ModelSetup& setup);

// ODE quaternion helpers.
inline Quat to_quat(const dReal* q) {
  return {q[0], q[1], q[2], q[3]};
}
inline Vec3 to_vec(const dReal* v) {
  return {v[0], v[1], v[2]};
}
Pose body_pose(dBodyID body);

}  // namespace wheg::engine::detail

namespace wheg::engine::detail {

// Capsule chain of an arc placed by `joints`, in the chassis frame of wheel w.
struct CapsuleChain {
  std::vector<Vec3> points_c;         // the chain's joints, A .. P
  std::vector<PartShape> capsules_c;  // one a segment, in the chassis frame
  Vec3 com_c{0.0, 0.0, 0.0};
};
CapsuleChain place_arc(const std::array<double, 3>& d_body_m, const ArcTemplate& arc,
                       const kin::ArcJoints& joints);

// An arc's capsules in its part frame: at the centre of mass, axes along the chassis' when
// placed as `chain` (both fidelities draw arcs so).
std::vector<PartShape> arc_part_shapes(const CapsuleChain& chain, double radius_m);

// Rotates the joints of arc 0 about D by `angle_rad` (arc k is arc 0 turned by 2 pi k / n).
kin::ArcJoints rotate_joints(const kin::ArcJoints& j, double angle_rad);

}  // namespace wheg::engine::detail
