#pragma once
// Robot-against-world collision (engine-internal): collide, drop near-duplicates, make
// contact joints with force feedback. The robot never collides with itself.

#include <ode/ode.h>

#include <vector>

#include <wheg/engine/scene.hpp>

#include "robot_model.hpp"

namespace wheg::engine::detail {

class ContactSolver {
 public:
  ContactSolver(dWorldID world, const ContactParams& params);
  ~ContactSolver();
  ContactSolver(const ContactSolver&) = delete;
  ContactSolver& operator=(const ContactSolver&) = delete;

  // Replaces last step's contact joints with this step's.
  void collide(dSpaceID robot, dSpaceID statics);
  // Once dWorldStep has filled the feedback.
  const std::vector<ContactRecord>& records() const { return records_; }
  std::size_t dropped_duplicates() const { return dropped_; }
  std::size_t feedback_overflow() const { return overflow_; }

 private:
  static void near_callback(void* data, dGeomID a, dGeomID b);
  void on_pair(dGeomID robot_geom, dGeomID static_geom);

  struct Kept {
    dBodyID body;
    Vec3 p;
  };

  dWorldID world_;
  ContactParams params_;
  dJointGroupID group_;
  std::vector<dContactGeom> scratch_;
  std::vector<dJointFeedback> feedback_;  // fixed capacity: its addresses are handed to ODE
  std::vector<ContactRecord> records_;
  std::vector<Kept> kept_;
  std::size_t dropped_ = 0;
  std::size_t overflow_ = 0;
};

}  // namespace wheg::engine::detail
