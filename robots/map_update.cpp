#include "robots/map_update.h"

#include "engine/voxel_walk.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace vantage::robots {

namespace {

// The voxels the segment from `from` (inside the world) to `to` crosses, in order, up to the world's edge; the
// last is the end voxel when the end lies inside.
std::vector<Eigen::Vector3i> segment_voxels(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  if (!world.voxel_at(from)) return {};
  VoxelWalk walk(world, from, to - from);
  std::vector<Eigen::Vector3i> voxels{walk.voxel()};
  while (walk.exit_t() <= 1.0 && walk.advance()) voxels.push_back(walk.voxel());
  return voxels;
}

}  // namespace

OccupancyLogOdds::OccupancyLogOdds(const World& belief) : values_(std::size_t(belief.voxel_count()), 0.0f) {
  for (int z = 0; z < belief.dims().z(); ++z)
    for (int y = 0; y < belief.dims().y(); ++y)
      for (int x = 0; x < belief.dims().x(); ++x) {
        const Cell c = belief.at({x, y, z});
        if (c.label != Label::unknown) at(belief, {x, y, z}) = c.is_free() ? clamp_min : clamp_max;
      }
}

MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence) {
  MapUpdate update;
  const Eigen::Vector3d origin = frame.left_pose.translation();
  const auto key = [&](const Eigen::Vector3i& v) {
    return (std::int64_t(v.z()) * belief.dims().y() + v.y()) * belief.dims().x() + v.x();
  };
  std::vector<Eigen::Vector3i> hits, misses;
  for (const Eigen::Vector3d& point : frame.points) {
    const auto voxels = segment_voxels(belief, origin, point);
    const auto end = belief.voxel_at(point);
    const bool hit = end && !voxels.empty() && voxels.back() == *end;
    misses.insert(misses.end(), voxels.begin(), voxels.end() - (hit ? 1 : 0));
    if (hit) hits.push_back(*end);
  }
  for (const Eigen::Vector3d& direction : frame.free_directions) {
    // max_depth is a camera-z limit; along the ray the range to the depth plane is longer, but the nearer
    // sphere is the safe bound.
    const auto voxels = segment_voxels(belief, origin, origin + direction * max_depth);
    misses.insert(misses.end(), voxels.begin(), voxels.end());
  }
  // Hits first, so that a voxel both hit and crossed in this frame counts as hit (occupied wins, as in OctoMap).
  std::unordered_set<std::int64_t> seen;
  for (const Eigen::Vector3i& voxel : hits) {
    if (!seen.insert(key(voxel)).second) continue;
    const Cell before = belief.at(voxel);
    bool occupied = true;
    if (evidence) {
      float& l = evidence->at(belief, voxel);
      l = std::min(OccupancyLogOdds::clamp_max, l + OccupancyLogOdds::hit);
      occupied = l > 0;
    }
    if (occupied && !before.is_solid()) {
      belief.set(voxel, Cell::occupied());
      ++update.newly_occupied;
    } else if (!occupied && before.label == Label::unknown) {
      belief.set(voxel, Cell::free());
      ++update.newly_free;
    }
    update.hit_voxels.push_back(voxel);
    update.hit_ranges.push_back((belief.centre(voxel) - origin).norm());
  }
  for (const Eigen::Vector3i& voxel : misses) {
    if (!seen.insert(key(voxel)).second) continue;
    const Cell before = belief.at(voxel);
    if (!evidence) {
      if (before.label == Label::unknown) {
        belief.set(voxel, Cell::free());
        ++update.newly_free;
      }
      continue;
    }
    float& l = evidence->at(belief, voxel);
    l = std::max(OccupancyLogOdds::clamp_min, l + OccupancyLogOdds::miss);
    if (l <= 0 && !before.is_free()) {
      belief.set(voxel, Cell::free());
      ++update.newly_free;
    }
  }
  return update;
}

BeliefMap::BeliefMap(World world, SensorModel model, double max_depth)
    : world_(std::move(world)), max_depth_(max_depth) {
  if (model == SensorModel::log_odds) evidence_.emplace(world_);
}

MapUpdate BeliefMap::integrate(const StereoFrame& frame) {
  return integrate_frame(world_, frame, max_depth_, evidence_ ? &*evidence_ : nullptr);
}

}  // namespace vantage::robots
