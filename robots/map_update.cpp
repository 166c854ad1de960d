#include "robots/map_update.h"

#include "engine/voxel_walk.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace vantage::robots {

namespace {

// Per voxel of one frame: crossed by a ray (kMissed), the end of a ray (kHit).
constexpr std::uint8_t kMissed = 1, kHit = 2;

// Walks the segment from `from` (inside the world) to `to`, up to the world's edge, marking the voxels it crosses
// as missed (voxels marked for the first time go to `touched`). For a point (`to_a_hit`) the last voxel is not
// marked when it is the point's own: its key is returned instead; otherwise -1.
std::int64_t walk_segment(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to, bool to_a_hit,
                          std::uint8_t* marks, std::vector<std::int64_t>& touched) {
  if (!world.voxel_at(from)) return -1;
  const auto end = to_a_hit ? world.voxel_at(to) : std::nullopt;
  const auto mark = [&](const Eigen::Vector3i& voxel) {
    const std::int64_t key = world.voxel_index(voxel);
    // Several threads mark the same voxels; whoever marks one first lists it.
    if (std::atomic_ref<std::uint8_t>(marks[key]).fetch_or(kMissed, std::memory_order_relaxed) == 0)
      touched.push_back(key);
  };
  VoxelWalk walk(world, from, to - from);
  for (;;) {
    const Eigen::Vector3i voxel = walk.voxel();
    // The walk ends where the segment does, or at the world's edge.
    const bool last = !(walk.exit_t() <= 1.0) || !walk.advance();
    if (last && end && voxel == *end) return world.voxel_index(voxel);
    mark(voxel);
    if (last) return -1;
  }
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

MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence,
                          std::vector<std::uint8_t>* scratch) {
  MapUpdate update;
  const Eigen::Vector3d origin = (frame.depth_pose ? *frame.depth_pose : frame.left_pose).translation();
  // The rays are walked in parallel into one mark per voxel (a frame's rays cross millions of voxels, most of
  // them many times); what a voxel becomes depends only on its marks, so the result is that of any ray order.
  std::vector<std::uint8_t> own_marks;
  std::vector<std::uint8_t>& mark_store = scratch ? *scratch : own_marks;
  if (mark_store.size() != std::size_t(belief.voxel_count())) mark_store.assign(std::size_t(belief.voxel_count()), 0);
  std::uint8_t* marks = mark_store.data();
  std::vector<std::int64_t> end_of_point(frame.points.size(), -1);
  tbb::enumerable_thread_specific<std::vector<std::int64_t>> touched;
  const std::size_t rays = frame.points.size() + frame.free_directions.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays, 256), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::int64_t>& mine = touched.local();
    for (std::size_t k = range.begin(); k < range.end(); ++k) {
      if (k < frame.points.size()) {
        end_of_point[k] = walk_segment(belief, origin, frame.points[k], true, marks, mine);
      } else {
        // Free up to max_depth along the ray: the stereo range is a camera-z limit (the range to that plane is
        // longer, the sphere the safe bound), a depth camera's a range.
        const Eigen::Vector3d& direction = frame.free_directions[k - frame.points.size()];
        walk_segment(belief, origin, origin + direction * max_depth, false, marks, mine);
      }
    }
  });
  const auto voxel_of = [&](std::int64_t key) {
    const std::int64_t nx = belief.dims().x(), ny = belief.dims().y();
    return Eigen::Vector3i(int(key % nx), int(key / nx % ny), int(key / (nx * ny)));
  };

  // Hits first, in the order of the points, so that a voxel both hit and crossed in this frame counts as hit
  // (occupied wins, as in OctoMap) and planners see the hit voxels in a reproducible order.
  for (const std::int64_t key : end_of_point) {
    if (key < 0 || (marks[key] & kHit)) continue;
    marks[key] |= kHit;
    const Eigen::Vector3i voxel = voxel_of(key);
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
  for (const std::vector<std::int64_t>& keys : touched)
    for (const std::int64_t key : keys) {
      if (marks[key] & kHit) continue;
      const Eigen::Vector3i voxel = voxel_of(key);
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
  // Leave the marks cleared for the next frame: only the voxels this one touched.
  for (const std::vector<std::int64_t>& keys : touched)
    for (const std::int64_t key : keys) marks[key] = 0;
  for (const std::int64_t key : end_of_point)
    if (key >= 0) marks[key] = 0;
  return update;
}

BeliefMap::BeliefMap(World world, SensorModel model, double max_depth)
    : world_(std::move(world)), max_depth_(max_depth) {
  if (model == SensorModel::log_odds) evidence_.emplace(world_);
}

MapUpdate BeliefMap::integrate(const StereoFrame& frame) {
  return integrate_frame(world_, frame, max_depth_, evidence_ ? &*evidence_ : nullptr, &marks_);
}

}  // namespace vantage::robots
