// Voxel traversal along a ray (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", 1987): the
// exact walk the reference backend is built on, shared with whoever needs the voxels a ray passes (the CPU
// visibility test of volumetric counts, map updates along sensor rays).
#pragma once

#include "engine/view_counting.h"
#include "engine/world.h"

#include <algorithm>
#include <limits>
#include <span>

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

// True when the segment from `eye` to the candidate's centre crosses no solid voxel before the candidate's own:
// the visibility rule of the volumetric counts, exactly.
inline bool centre_visible(const World& world, const Eigen::Vector3d& eye, const VolumetricCandidate& candidate) {
  VoxelWalk walk(world, eye, candidate.centre - eye);
  while (walk.voxel() != candidate.voxel) {
    if (world.at(walk.voxel()).is_solid()) return false;
    // The segment ends at t = 1 inside the candidate; the walk cannot pass it, so this only guards rounding.
    if (walk.exit_t() > 1.0 + 1e-9 || !walk.advance()) return true;
  }
  return true;
}

// centre_visible for each candidate, the exact CPU form of a VisibilityTest (engine/view_counting.h).
inline void centre_visibility(const World& world, const Eigen::Vector3d& eye,
                              std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
  for (std::size_t c = 0; c < candidates.size(); ++c) visible[c] = centre_visible(world, eye, candidates[c]);
}

}  // namespace vantage
