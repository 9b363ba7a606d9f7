#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/obstacles.hpp>
#include <wheg/engine/world.hpp>
#include <wheg/robot/arc_curve.hpp>
#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/height_extension.hpp>

#include "contacts.hpp"
#include "ode_runtime.hpp"
#include "robot_model.hpp"
#include "static_world.hpp"
#include "wheel_geometry.hpp"

namespace wheg::engine {
namespace {

constexpr double kStartGap_m = 0.002;  // the lowest tip starts this far above the ground
constexpr double kMaxCorrectingVel_m_s = 1.0;
constexpr double kEdgeMargin_m = 0.3;  // chassis centre to terrain edge: the wheels reach 0.3 m

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format_time(double t_s) {
  std::ostringstream out;
  out.precision(6);
  out << t_s;
  return out.str();
}

// An explicit bushing of stiffness k between bodies is stable while omega h stays below 2
// (symplectic Euler) for every mode it drives: a wheel against the chassis, the chassis
// turning against four wheels held by the ground, a wheel tilting. These estimates leave out
// the coupling of the modes, so the limit keeps omega h below 1.3: with 1.5, wheg5-paper at
// 1 ms accepted 3.3e5 N/m and diverged within 0.07 s (3.0e5 ran), while at 0.5 ms 1.5e6 ran
// (docs/validation.md, "Stability of the bushing").
Status check_bushing(const RobotDescription& robot, const PhysicsParams& p) {
  constexpr double kMaxOmegaH = 1.3;
  const double h = p.step_s;
  const Chassis& c = robot.chassis;
  const double lx = c.size_m[0];
  const double ly = c.size_m[1];
  const double lz = c.size_m[2];
  const std::array<double, 3> inertia{c.mass_kg * (ly * ly + lz * lz) / 12.0,
                                      c.mass_kg * (lx * lx + lz * lz) / 12.0,
                                      c.mass_kg * (lx * lx + ly * ly) / 12.0};
  std::array<double, 3> lever2{};
  double k_limit = 1e300;
  double kr_limit = 1e300;
  for (const auto& w : robot.wheels) {
    const auto& d = w.p_body_wheel_m;
    lever2[0] += d[1] * d[1] + d[2] * d[2];
    lever2[1] += d[0] * d[0] + d[2] * d[2];
    lever2[2] += d[0] * d[0] + d[1] * d[1];
    const double m_wheel = w.outer_hub_mass_kg + w.inner_hub_mass_kg + w.n_arcs * w.arc_mass_kg;
    // The hub's seat: the chassis, or the suspension's carriage (the lighter partner).
    const double m_seat = w.suspension ? w.drive_box_mass_kg : c.mass_kg;
    const double mu = m_wheel * m_seat / (m_wheel + m_seat);
    k_limit = std::fmin(k_limit, mu * std::pow(kMaxOmegaH / h, 2));
    const double r = w.four_bar.DA_m;
    const double tilt = 0.5 * w.n_arcs * w.arc_mass_kg * r * r + 0.25 * w.outer_hub_mass_kg * r * r;
    kr_limit = std::fmin(kr_limit, tilt * std::pow(kMaxOmegaH / h, 2));
  }
  for (std::size_t a = 0; a < 3; ++a) {
    k_limit = std::fmin(k_limit, inertia[a] * std::pow(kMaxOmegaH / h, 2) / lever2[a]);
  }
  auto num = [](double x) {
    std::ostringstream out;
    out.precision(3);
    out << x;
    return out.str();
  };
  if (p.axle_stiffness_n_m > k_limit) {
    return Error{"must be <= " + num(k_limit) + " for a stable explicit bushing at step_s " +
                     num(h) + " with this robot (got " + num(p.axle_stiffness_n_m) + ")",
                 "physics.axle_stiffness_n_m"};
  }
  if (p.axle_tilt_stiffness_nm_rad > kr_limit) {
    return Error{"must be <= " + num(kr_limit) + " for a stable explicit bushing at step_s " +
                     num(h) + " with this robot (got " + num(p.axle_tilt_stiffness_nm_rad) + ")",
                 "physics.axle_tilt_stiffness_nm_rad"};
  }
  return Status::success();
}

}  // namespace

class World::Impl {
 public:
  Impl(const RobotDescription& r, const Scene& s, const WorldOptions& o, StaticGeometry g)
      : robot(r), scene(s), options(o), drivetrain(r), statics(std::move(g)) {}

  ~Impl() {
    model.reset();
    contacts.reset();  // its joint group, before the world
    static_world.reset();
    if (robot_space != nullptr) dSpaceDestroy(robot_space);
    if (static_space != nullptr) dSpaceDestroy(static_space);
    if (world != nullptr) dWorldDestroy(world);
    if (threading != nullptr) dThreadingFreeImplementation(threading);
  }

  Status build();
  Status step();

  RobotDescription robot;
  Scene scene;
  WorldOptions options;
  Drivetrain drivetrain;
  StaticGeometry statics;

  dWorldID world = nullptr;
  dSpaceID robot_space = nullptr;
  dSpaceID static_space = nullptr;
  dThreadingImplementationID threading = nullptr;
  std::unique_ptr<detail::StaticWorld> static_world;
  std::unique_ptr<detail::ContactSolver> contacts;
  std::unique_ptr<detail::RobotModel> model;

  std::array<double, kHubCount> motor_nm{};
  Vec3 push_n{0.0, 0.0, 0.0};
  double t_s = 0.0;  // steps * h_s, not a running sum: no drift over long runs
  std::uint64_t steps = 0;
  double h_s = 0.001;
  Vec3 v_prev{0.0, 0.0, 0.0};
  ImuSample imu{};
  std::vector<ArcContact> arc_contacts;
  bool chassis_contact = false;
  StepProfile profile{};
  std::optional<Error> broken;
};

Status World::Impl::build() {
  detail::ensure_ode_thread();
  h_s = scene.physics.step_s;
  if (scene.physics.axle == AxleModel::automatic) {
    // The bushing is about 5x faster and within 1 mm of the hinge (parity_test); a robot or
    // step it cannot hold stably gets the exact hinge rather than an error.
    scene.physics.axle =
        options.fidelity == Fidelity::articulated && check_bushing(robot, scene.physics).ok()
            ? AxleModel::bushing
            : AxleModel::hinge;
  }
  if (options.fidelity == Fidelity::articulated && scene.physics.axle == AxleModel::bushing) {
    if (auto s = check_bushing(robot, scene.physics); !s) return s;
  }
  const RobotStart start = options.start.value_or(scene.start);

  detail::ModelSetup setup;
  setup.robot = &robot;
  setup.drivetrain = &drivetrain;
  setup.step_s = h_s;
  setup.physics = scene.physics;
  setup.q_world_chassis = math::quat_yaw(start.yaw_rad);
  double z_chassis = -1e9;
  for (std::size_t w = 0; w < kWheelCount; ++w) {
    const WheelModule& module = robot.wheels[w];
    const FourBar& fb = module.four_bar;
    double e0 = kin::rolling_offset_rad(fb);
    if (start.height_m) {
      auto x = kin::extension_for_height(fb, module.n_arcs, *start.height_m);
      if (!x) return Error{x.error().message, "start.height_m"};
      e0 = x->offset_below_rad;
    }
    setup.hubs[w] = kin::HubAngles{start.outer_hub_rad[w], start.outer_hub_rad[w] + e0};
    auto tmpl = detail::make_arc_template(fb, module.arc_mass_kg, kin::kArcSegments);
    if (!tmpl) return Error{tmpl.error().message, "robot.wheels[" + std::to_string(w) + "]"};
    setup.arcs[w] = *tmpl;
    auto lowest = detail::wheel_lowest_m(fb, module.n_arcs, *tmpl, setup.hubs[w]);
    if (!lowest) return Error{lowest.error().message, "start"};
    // The highest ground under the wheel's footprint along the heading.
    const Vec3 d = math::rotate(setup.q_world_chassis, module.p_body_wheel_m);
    const Vec3 heading = math::rotate(setup.q_world_chassis, {1.0, 0.0, 0.0});
    double ground = -1e9;
    for (int i = -15; i <= 15; ++i) {
      const double x = start.position_m[0] + d[0] + 0.01 * i * heading[0];
      const double y = start.position_m[1] + d[1] + 0.01 * i * heading[1];
      ground = std::fmax(ground, statics.ground_height_at(x, y));
    }
    z_chassis = std::fmax(z_chassis, ground + kStartGap_m - module.p_body_wheel_m[2] - *lowest);
  }
  setup.p_world_chassis_m = {start.position_m[0], start.position_m[1], z_chassis};

  world = dWorldCreate();
  dWorldSetGravity(world, 0.0, 0.0, -scene.physics.gravity_m_s2);
  dWorldSetERP(world, scene.physics.erp);
  dWorldSetCFM(world, scene.physics.cfm);
  dWorldSetContactSurfaceLayer(world, scene.contact.surface_layer_m);
  dWorldSetContactMaxCorrectingVel(world, kMaxCorrectingVel_m_s);
  dWorldSetAutoDisableFlag(world, 0);
  // One single-threaded implementation per world: two worlds in two threads otherwise
  // share ODE's default and crash (facts.md 7).
  threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading),
                                       threading);
  dWorldSetStepIslandsProcessingMaxThreadCount(world, 1);
  robot_space = dSimpleSpaceCreate(nullptr);
  static_space =
      statics.shapes.size() > 8 ? dHashSpaceCreate(nullptr) : dSimpleSpaceCreate(nullptr);
  static_world = std::make_unique<detail::StaticWorld>(static_space, statics);
  contacts = std::make_unique<detail::ContactSolver>(world, scene.contact);

  setup.world = world;
  setup.space = robot_space;
  auto m = options.fidelity == Fidelity::articulated ? detail::make_articulated_model(setup)
                                                     : detail::make_reduced_model(setup);
  if (!m) return m.error();
  model = std::move(m).value();
  arc_contacts.assign(static_cast<std::size_t>(model->arc_count()), ArcContact{});
  imu.q_world_body = setup.q_world_chassis;
  imu.accel_body_m_s2 = {0.0, 0.0, scene.physics.gravity_m_s2};
  return Status::success();
}

Status World::Impl::step() {
  if (broken) return *broken;
  detail::ensure_ode_thread();
  const auto t0 = options.profile ? Clock::now() : Clock::time_point{};
  for (std::size_t i = 0; i < kHubCount; ++i) {
    if (!std::isfinite(motor_nm[i])) {
      broken = Error{"non-finite motor torque on hub " + std::to_string(i) + " (" +
                         model->parts()[outer_hub_part_index(robot, i / 2) + i % 2].name +
                         ") at t = " + format_time(t_s) + " s",
                     "physics"};
      return *broken;
    }
  }
  if (!std::isfinite(push_n[0]) || !std::isfinite(push_n[1]) || !std::isfinite(push_n[2])) {
    broken = Error{"non-finite external force on the chassis at t = " + format_time(t_s) + " s",
                   "physics"};
    return *broken;
  }
  model->apply_hub_torques(drivetrain.hub_from_motor_torque(motor_nm));
  dBodyID chassis = model->chassis();
  if (push_n != Vec3{0.0, 0.0, 0.0}) {
    dBodyAddForce(chassis, push_n[0], push_n[1], push_n[2]);
    push_n = {0.0, 0.0, 0.0};
  }
  const auto t_model = options.profile ? Clock::now() : Clock::time_point{};
  model->before_collide();
  const auto t1 = options.profile ? Clock::now() : Clock::time_point{};
  contacts->collide(robot_space, static_space);
  const auto t2 = options.profile ? Clock::now() : Clock::time_point{};
  const int ok = dWorldStep(world, h_s);
  const auto t3 = options.profile ? Clock::now() : Clock::time_point{};
  t_s = static_cast<double>(++steps) * h_s;
  if (ok == 0) {
    broken =
        Error{"dWorldStep failed (out of memory) at t = " + format_time(t_s) + " s", "physics"};
    return *broken;
  }

  for (auto& a : arc_contacts) a = ArcContact{};
  chassis_contact = false;
  for (const auto& c : contacts->records()) {
    if (c.arc_index < 0) {
      chassis_contact = true;
      continue;
    }
    if (c.feedback == nullptr) continue;
    ArcContact& a = arc_contacts[static_cast<std::size_t>(c.arc_index)];
    const Vec3 f = detail::to_vec(c.feedback->f1);
    a.f_world_n = math::add(a.f_world_n, f);
    a.normal_n += f[2];  // contact normals are close to +z on this ground
    ++a.contacts;
  }
  const auto t4 = options.profile ? Clock::now() : Clock::time_point{};
  model->after_step(contacts->records());
  const auto t5 = options.profile ? Clock::now() : Clock::time_point{};
  if (const std::string why = model->check_bodies(); !why.empty()) {
    broken = Error{"simulation diverged at t = " + format_time(t_s) + " s: " + why, "physics"};
    return *broken;
  }
  if (statics.heightfield) {
    // Beyond the heightfield the wheels fall off its edge (and ODE's step cost jumps): stop
    // with the reason instead.
    const HeightfieldGrid& g = *statics.heightfield;
    const dReal* p = dBodyGetPosition(chassis);
    if (p[0] < g.x0_m + kEdgeMargin_m || p[0] > g.x1_m() - kEdgeMargin_m ||
        p[1] < g.y0_m + kEdgeMargin_m || p[1] > g.y1_m() - kEdgeMargin_m) {
      std::ostringstream why;
      why << "the robot reached the terrain's edge at t = " << format_time(t_s) << " s (chassis at "
          << p[0] << ", " << p[1] << " m; terrain x " << g.x0_m << ".." << g.x1_m() << ", y "
          << g.y0_m << ".." << g.y1_m() << " m): make terrain.size_m larger";
      broken = Error{why.str(), "terrain.size_m"};
      return *broken;
    }
  }

  const Quat q = detail::to_quat(dBodyGetQuaternion(chassis));
  const Vec3 v = detail::to_vec(dBodyGetLinearVel(chassis));
  const Vec3 accel = math::scale(1.0 / h_s, math::sub(v, v_prev));
  v_prev = v;
  imu.t_s = t_s;
  imu.q_world_body = q;
  imu.gyro_body_rad_s =
      math::rotate(math::conjugate(q), detail::to_vec(dBodyGetAngularVel(chassis)));
  imu.accel_body_m_s2 = math::rotate(math::conjugate(q),
                                     math::add(accel, Vec3{0.0, 0.0, scene.physics.gravity_m_s2}));
  if (options.profile) {
    ++profile.steps;
    profile.collide_s += std::chrono::duration<double>(t2 - t1).count();
    profile.solve_s += std::chrono::duration<double>(t3 - t2).count();
    profile.model_s += std::chrono::duration<double>((t1 - t_model) + (t5 - t4)).count();
    profile.total_s += seconds_since(t0);
    profile.contacts += contacts->records().size();
    profile.duplicates = contacts->dropped_duplicates();
  }
  return Status::success();
}

Expected<std::unique_ptr<World>> World::create(const RobotDescription& robot, const Scene& scene,
                                               const WorldOptions& options) {
  auto statics = build_static_geometry(scene);
  if (!statics) return statics.error();
  auto impl = std::make_unique<Impl>(robot, scene, options, std::move(statics).value());
  if (auto s = impl->build(); !s) return s.error();
  return std::unique_ptr<World>(new World(std::move(impl)));
}

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;

Fidelity World::fidelity() const {
  return impl_->options.fidelity;
}
const RobotDescription& World::robot() const {
  return impl_->robot;
}
const Scene& World::scene() const {
  return impl_->scene;
}
const Drivetrain& World::drivetrain() const {
  return impl_->drivetrain;
}
double World::time_s() const {
  return impl_->t_s;
}
double World::step_s() const {
  return impl_->h_s;
}
void World::set_motor_torques(const std::array<double, kHubCount>& torque_nm) {
  impl_->motor_nm = torque_nm;
}
void World::add_chassis_force(const Vec3& f_world_n) {
  impl_->push_n = math::add(impl_->push_n, f_world_n);
}
Status World::step() {
  return impl_->step();
}
const std::array<HubState, kHubCount>& World::hubs() const {
  return impl_->model->hubs();
}
BodyPose World::chassis_pose() const {
  const Pose p = detail::body_pose(impl_->model->chassis());
  BodyPose b;
  b.p_world_body_m = p.p_m;
  b.q_world_body = p.q;
  return b;
}
const ImuSample& World::imu() const {
  return impl_->imu;
}
const std::vector<ArcContact>& World::arc_contacts() const {
  return impl_->arc_contacts;
}
bool World::chassis_contact() const {
  return impl_->chassis_contact;
}
double World::loop_error_m() const {
  return impl_->model->loop_error_m();
}
double World::axle_error_m() const {
  return impl_->model->axle_error_m();
}
double World::suspension_travel_m(std::size_t wheel) const {
  return impl_->model->suspension_travel_m(wheel);
}
const std::vector<RobotPart>& World::parts() const {
  return impl_->model->parts();
}
void World::part_poses(std::vector<Pose>& out) const {
  impl_->model->part_poses(out);
}
const StaticGeometry& World::static_geometry() const {
  return impl_->statics;
}
double World::probe_ground_m(double x_m, double y_m) const {
  detail::ensure_ode_thread();
  constexpr double kTop_m = 100.0;
  dGeomID ray = dCreateRay(nullptr, 2.0 * kTop_m);
  dGeomRaySet(ray, x_m, y_m, kTop_m, 0.0, 0.0, -1.0);
  dGeomRaySetClosestHit(ray, 1);  // trimeshes: the top surface, not any hit
  double best = std::nan("");
  for (dGeomID g : impl_->static_world->geoms()) {
    dContactGeom c;
    int hits = 0;
    if (detail::needs_trimesh_lock(ray, g)) {
      const std::lock_guard lock(detail::trimesh_collision_mutex());
      hits = dCollide(ray, g, 1, &c, sizeof(dContactGeom));
    } else {
      hits = dCollide(ray, g, 1, &c, sizeof(dContactGeom));
    }
    if (hits > 0) {
      if (!(c.pos[2] <= best)) best = c.pos[2];
    }
  }
  dGeomDestroy(ray);
  return best;
}

const StepProfile& World::profile() const {
  return impl_->profile;
}

}  // namespace wheg::engine
