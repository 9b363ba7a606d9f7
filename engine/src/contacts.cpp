#include "contacts.hpp"

#include <wheg/core/vec3.hpp>

#include "ode_runtime.hpp"

namespace wheg::engine::detail {
namespace {

constexpr std::size_t kFeedbackCapacity = 4096;

}  // namespace

ContactSolver::ContactSolver(dWorldID world, const ContactParams& params)
    : world_(world), params_(params), group_(dJointGroupCreate(0)) {
  scratch_.resize(static_cast<std::size_t>(params.max_contacts_per_pair));
  feedback_.resize(kFeedbackCapacity);
  records_.reserve(256);
  kept_.reserve(256);
}

ContactSolver::~ContactSolver() {
  dJointGroupDestroy(group_);
}

void ContactSolver::collide(dSpaceID robot, dSpaceID statics) {
  dJointGroupEmpty(group_);
  records_.clear();
  kept_.clear();
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot), reinterpret_cast<dGeomID>(statics), this,
                 &ContactSolver::near_callback);
}

void ContactSolver::near_callback(void* data, dGeomID a, dGeomID b) {
  auto* self = static_cast<ContactSolver*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &ContactSolver::near_callback);
    return;
  }
  const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
  const bool a_is_robot =
      ta != nullptr && (ta->kind == GeomTag::Kind::arc || ta->kind == GeomTag::Kind::chassis);
  if (a_is_robot) {
    self->on_pair(a, b);
  } else {
    self->on_pair(b, a);
  }
}

void ContactSolver::on_pair(dGeomID robot_geom, dGeomID static_geom) {
  const auto* rt = static_cast<const GeomTag*>(dGeomGetData(robot_geom));
  const auto* st = static_cast<const GeomTag*>(dGeomGetData(static_geom));
  if (rt == nullptr || st == nullptr) return;
  int n = 0;
  if (needs_trimesh_lock(robot_geom, static_geom)) {
    const std::lock_guard lock(trimesh_collision_mutex());
    n = dCollide(robot_geom, static_geom, static_cast<int>(scratch_.size()), scratch_.data(),
                 sizeof(dContactGeom));
  } else {
    n = dCollide(robot_geom, static_geom, static_cast<int>(scratch_.size()), scratch_.data(),
                 sizeof(dContactGeom));
  }
  if (n <= 0) return;
  dBodyID body = dGeomGetBody(robot_geom);
  const double mu = st->friction >= 0.0 ? st->friction : params_.friction;
  const double dedup2 = params_.dedup_distance_m * params_.dedup_distance_m;
  for (int i = 0; i < n; ++i) {
    const dContactGeom& cg = scratch_[static_cast<std::size_t>(i)];
    const Vec3 p{cg.pos[0], cg.pos[1], cg.pos[2]};
    // Where capsules of one arc meet (or a capsule meets the next on the outer hub) the
    // collider reports the same spot twice; the duplicates made dWorldStep's LCP fail.
    bool duplicate = false;
    for (const Kept& k : kept_) {
      if (k.body == body) {
        const Vec3 d = math::sub(k.p, p);
        if (math::dot(d, d) < dedup2) {
          duplicate = true;
          break;
        }
      }
    }
    if (duplicate) {
      ++dropped_;
      continue;
    }
    kept_.push_back({body, p});
    dContact c{};
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = mu;
    c.surface.soft_erp = params_.soft_erp;
    c.surface.soft_cfm = params_.soft_cfm;
    c.geom = cg;
    // dCollide(robot, static) gives a normal that pushes the robot geom out when the joint
    // is attached (robot body, static world).
    dJointID j = dJointCreateContact(world_, group_, &c);
    dJointAttach(j, body, nullptr);
    ContactRecord rec;
    rec.arc_index = rt->kind == GeomTag::Kind::arc ? rt->arc_index : -1;
    rec.body = body;
    rec.p_world_m = p;
    if (records_.size() < feedback_.size()) {
      rec.feedback = &feedback_[records_.size()];
      dJointSetFeedback(j, rec.feedback);
    } else {
      ++overflow_;
    }
    records_.push_back(rec);
  }
}

}  // namespace wheg::engine::detail
