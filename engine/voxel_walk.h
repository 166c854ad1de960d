// Voxel traversal along a ray (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", 1987): the
// walk the reference backend casts its pixel rays with, shared with whoever needs the voxels a ray passes (map
// updates along sensor rays). The visibility of volumetric counts has its own exact walk
// (engine/segment_visibility.h).
#pragma once

#include "engine/world.h"

#include <algorithm>
#include <limits>

namespace vantage {

// Walks the voxels a ray passes through, in order, reporting each crossing from one voxel into the next.
class VoxelWalk {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

 public:
  // `origin` must lie inside the world.
  VoxelWalk(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) : world_(world) {
    const Eigen::Vector3d p = (origin - world.origin()) / world.resolution();
    voxel_ = p.array().floor().cast<int>().matrix().cwiseMax(0).cwiseMin(world.dims() - Eigen::Vector3i::Ones());
    for (int axis = 0; axis < 3; ++axis) {
      const double d = direction[axis] / world.resolution();  // voxels per unit of t
      if (d > 0) {
        step_[axis] = 1;
        t_delta_[axis] = 1.0 / d;
        t_next_[axis] = (voxel_[axis] + 1 - p[axis]) / d;
      } else if (d < 0) {
        step_[axis] = -1;
        t_delta_[axis] = -1.0 / d;
        t_next_[axis] = (voxel_[axis] - p[axis]) / d;
      } else {
        step_[axis] = 0;
        t_delta_[axis] = kInfinity;
        t_next_[axis] = kInfinity;
      }
    }
  }

  const Eigen::Vector3i& voxel() const { return voxel_; }
  // The ray parameter at which the walk leaves the current voxel.
  double exit_t() const { return std::min({t_next_[0], t_next_[1], t_next_[2]}); }
  // Moves into the next voxel; false when that voxel lies outside the world (the voxel stays unchanged).
  bool advance() {
    int axis = 0;
    if (t_next_[1] < t_next_[axis]) axis = 1;
    if (t_next_[2] < t_next_[axis]) axis = 2;
    Eigen::Vector3i next = voxel_;
    next[axis] += step_[axis];
    if (!world_.contains(next)) return false;
    voxel_ = next;
    t_next_[axis] += t_delta_[axis];
    return true;
  }

 private:
  const World& world_;
  Eigen::Vector3i voxel_;
  int step_[3];
  double t_delta_[3], t_next_[3];
};

}  // namespace vantage
