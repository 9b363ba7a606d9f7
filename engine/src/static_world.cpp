#include "static_world.hpp"

#include <numbers>

#include <wheg/core/rotation.hpp>

namespace wheg::engine::detail {
namespace {

// Solid below the heightfield's lowest sample: nothing sinks through a thin shell.
constexpr double kHeightfieldThickness_m = 0.2;

void place(dGeomID g, const Pose& pose) {
  dGeomSetPosition(g, pose.p_m[0], pose.p_m[1], pose.p_m[2]);
  const dQuaternion q{pose.q[0], pose.q[1], pose.q[2], pose.q[3]};
  dGeomSetQuaternion(g, q);
}

}  // namespace

StaticWorld::StaticWorld(dSpaceID space, const StaticGeometry& geometry) {
  auto tag_of = [this](GeomTag::Kind kind, double friction) {
    GeomTag t;
    t.kind = kind;
    t.friction = friction;
    tags_.push_back(std::make_unique<GeomTag>(t));
    return tags_.back().get();
  };
  if (geometry.ground_plane) {
    dGeomID g = dCreatePlane(space, 0.0, 0.0, 1.0, 0.0);
    dGeomSetData(g, tag_of(GeomTag::Kind::ground, geometry.ground_friction));
    geoms_.push_back(g);
  }
  if (geometry.heightfield) {
    const HeightfieldGrid& hf = *geometry.heightfield;
    // ODE's heightfield is y-up with samples along its local x (width) and z (depth).
    // Turned +90 deg about x, local z points along world -y, so its depth index runs
    // against our iy.
    std::vector<double> ode_order(hf.z_m.size());
    for (int j = 0; j < hf.ny; ++j) {
      for (int i = 0; i < hf.nx; ++i) {
        ode_order[static_cast<std::size_t>(j) * static_cast<std::size_t>(hf.nx) +
                  static_cast<std::size_t>(i)] = hf.sample(i, hf.ny - 1 - j);
      }
    }
    heightfield_ = dGeomHeightfieldDataCreate();
    const double width = (hf.nx - 1) * hf.dx_m;
    const double depth = (hf.ny - 1) * hf.dy_m;
    dGeomHeightfieldDataBuildDouble(heightfield_, ode_order.data(), 1, width, depth, hf.nx, hf.ny,
                                    1.0, 0.0, kHeightfieldThickness_m, 0);
    dGeomHeightfieldDataSetBounds(heightfield_, hf.min_z_m(), hf.max_z_m());
    dGeomID g = dCreateHeightfield(space, heightfield_, 1);
    Pose pose;
    pose.p_m = {hf.x0_m + 0.5 * width, hf.y0_m + 0.5 * depth, 0.0};
    pose.q = math::quat_axis_angle({1.0, 0.0, 0.0}, 0.5 * std::numbers::pi);
    place(g, pose);
    dGeomSetData(g, tag_of(GeomTag::Kind::ground, geometry.ground_friction));
    geoms_.push_back(g);
  }
  for (const Shape& s : geometry.shapes) {
    dGeomID g = nullptr;
    switch (s.kind) {
      case ShapeKind::plane: {
        const Vec3 n = math::rotate(s.pose.q, {0.0, 0.0, 1.0});
        g = dCreatePlane(space, n[0], n[1], n[2], math::dot(n, s.pose.p_m));
        break;
      }
      case ShapeKind::box:
        g = dCreateBox(space, s.size_m[0], s.size_m[1], s.size_m[2]);
        place(g, s.pose);
        break;
      case ShapeKind::sphere:
        g = dCreateSphere(space, s.radius_m);
        place(g, s.pose);
        break;
      case ShapeKind::capsule:
        g = dCreateCapsule(space, s.radius_m, s.length_m);
        place(g, s.pose);
        break;
      case ShapeKind::cylinder:
        g = dCreateCylinder(space, s.radius_m, s.length_m);
        place(g, s.pose);
        break;
      case ShapeKind::mesh: {
        auto mesh = std::make_unique<Mesh>();
        mesh->vertices.assign(s.vertices_m.begin(), s.vertices_m.end());
        mesh->indices.assign(s.triangles.begin(), s.triangles.end());
        mesh->data = dGeomTriMeshDataCreate();
        dGeomTriMeshDataBuildDouble(mesh->data, mesh->vertices.data(), 3 * sizeof(dReal),
                                    static_cast<int>(mesh->vertices.size() / 3),
                                    mesh->indices.data(), static_cast<int>(mesh->indices.size()),
                                    3 * sizeof(dTriIndex));
        g = dCreateTriMesh(space, mesh->data, nullptr, nullptr, nullptr);
        place(g, s.pose);
        meshes_.push_back(std::move(mesh));
        break;
      }
    }
    dGeomSetData(g, tag_of(GeomTag::Kind::obstacle, s.friction));
    geoms_.push_back(g);
  }
}

StaticWorld::~StaticWorld() {
  for (dGeomID g : geoms_) dGeomDestroy(g);
  for (auto& m : meshes_) dGeomTriMeshDataDestroy(m->data);
  if (heightfield_ != nullptr) dGeomHeightfieldDataDestroy(heightfield_);
}

}  // namespace wheg::engine::detail
