#pragma once
// ODE geoms for a StaticGeometry (engine-internal). Owns the heightfield and trimesh data
// that ODE only points at.

#include <ode/ode.h>

#include <memory>
#include <vector>

#include <wheg/engine/geometry.hpp>

#include "robot_model.hpp"

namespace wheg::engine::detail {

class StaticWorld {
 public:
  StaticWorld(dSpaceID space, const StaticGeometry& geometry);
  ~StaticWorld();
  StaticWorld(const StaticWorld&) = delete;
  StaticWorld& operator=(const StaticWorld&) = delete;

  const std::vector<dGeomID>& geoms() const { return geoms_; }

 private:
  struct Mesh {
    std::vector<dReal> vertices;
    std::vector<dTriIndex> indices;
    dTriMeshDataID data = nullptr;
  };
  std::vector<dGeomID> geoms_;
  std::vector<std::unique_ptr<Mesh>> meshes_;
  std::vector<std::unique_ptr<GeomTag>> tags_;
  dHeightfieldDataID heightfield_ = nullptr;
};

}  // namespace wheg::engine::detail
