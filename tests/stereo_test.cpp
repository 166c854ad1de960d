// The map update from stereo frames: the hard rule and OctoMap's log-odds sensor model, on one row of voxels
// where every ray is a straight walk along x, so the hits and misses of each voxel can be counted by hand.
#include "robots/map_update.h"

#include "engine/voxel_walk.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_set>

namespace vantage::robots {
namespace {

StereoFrame frame_towards(double x_end) {
  StereoFrame frame;
  frame.left_pose = Pose(Eigen::Translation3d(0.05, 0.05, 0.05));
  frame.points = {{x_end, 0.05, 0.05}};
  frame.point_landmarks = {0};
  return frame;
}

TEST(StereoMapUpdate, LogOddsClearAStrayHitAfterThreeMisses) {
  World belief(Eigen::Vector3d::Zero(), 0.1, {10, 1, 1}, Cell::unknown());
  OccupancyLogOdds evidence(belief);
  // A stray point in voxel 5: voxels 0-4 missed once (free), voxel 5 hit once: log-odds log(0.7/0.3) > 0.
  MapUpdate first = integrate_frame(belief, frame_towards(0.55), 5.0, &evidence);
  EXPECT_EQ(first.newly_occupied, 1);
  EXPECT_EQ(first.newly_free, 5);
  EXPECT_TRUE(belief.at({5, 0, 0}).is_solid());
  EXPECT_NEAR(evidence.at(belief, {5, 0, 0}), std::log(0.7 / 0.3), 1e-4);
  // Rays to voxel 9 cross voxel 5: each adds log(0.4/0.6). After two: 0.847 − 0.811 > 0, still occupied; after
  // three: < 0, free (OctoMap's threshold 0.5 = log-odds 0).
  integrate_frame(belief, frame_towards(0.95), 5.0, &evidence);
  integrate_frame(belief, frame_towards(0.95), 5.0, &evidence);
  EXPECT_TRUE(belief.at({5, 0, 0}).is_solid());
  const MapUpdate third = integrate_frame(belief, frame_towards(0.95), 5.0, &evidence);
  EXPECT_TRUE(belief.at({5, 0, 0}).is_free());
  EXPECT_EQ(third.newly_free, 1);
  EXPECT_TRUE(belief.at({9, 0, 0}).is_solid());
  // Misses saturate at the clamp: voxel 0 was crossed four times.
  EXPECT_NEAR(evidence.at(belief, {0, 0, 0}), std::max(OccupancyLogOdds::clamp_min, 4 * OccupancyLogOdds::miss), 1e-6);
}

TEST(StereoMapUpdate, WithoutEvidenceAHitStaysOccupied) {
  World belief(Eigen::Vector3d::Zero(), 0.1, {10, 1, 1}, Cell::unknown());
  integrate_frame(belief, frame_towards(0.55), 5.0);
  for (int k = 0; k < 5; ++k) integrate_frame(belief, frame_towards(0.95), 5.0);
  EXPECT_TRUE(belief.at({5, 0, 0}).is_solid());
  EXPECT_TRUE(belief.at({4, 0, 0}).is_free());
}

TEST(StereoMapUpdate, AVoxelHitAndCrossedInOneFrameCountsAsHit) {
  World belief(Eigen::Vector3d::Zero(), 0.1, {10, 1, 1}, Cell::unknown());
  OccupancyLogOdds evidence(belief);
  StereoFrame frame = frame_towards(0.55);
  frame.points.push_back({0.95, 0.05, 0.05});  // this ray crosses voxel 5, which the first one hits
  frame.point_landmarks.push_back(0);
  integrate_frame(belief, frame, 5.0, &evidence);
  EXPECT_NEAR(evidence.at(belief, {5, 0, 0}), OccupancyLogOdds::hit, 1e-6);
  EXPECT_NEAR(evidence.at(belief, {7, 0, 0}), OccupancyLogOdds::miss, 1e-6);  // crossed by one ray, counted once
}

// The map update as it was before its rays were walked in parallel (one thread, a hash set of the voxels seen),
// kept verbatim as the oracle of the parallel one: the same voxels, labels, evidence and hit order.
// The voxels the segment from `from` (inside the world) to `to` crosses, in order, up to the world's edge; the
// last is the end voxel when the end lies inside.
std::vector<Eigen::Vector3i> old_segment_voxels(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  if (!world.voxel_at(from)) return {};
  VoxelWalk walk(world, from, to - from);
  std::vector<Eigen::Vector3i> voxels{walk.voxel()};
  while (walk.exit_t() <= 1.0 && walk.advance()) voxels.push_back(walk.voxel());
  return voxels;
}


MapUpdate sequential_integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence) {
  MapUpdate update;
  const Eigen::Vector3d origin = frame.left_pose.translation();
  const auto key = [&](const Eigen::Vector3i& v) {
    return (std::int64_t(v.z()) * belief.dims().y() + v.y()) * belief.dims().x() + v.x();
  };
  std::vector<Eigen::Vector3i> hits, misses;
  for (const Eigen::Vector3d& point : frame.points) {
    const auto voxels = old_segment_voxels(belief, origin, point);
    const auto end = belief.voxel_at(point);
    const bool hit = end && !voxels.empty() && voxels.back() == *end;
    misses.insert(misses.end(), voxels.begin(), voxels.end() - (hit ? 1 : 0));
    if (hit) hits.push_back(*end);
  }
  for (const Eigen::Vector3d& direction : frame.free_directions) {
    // max_depth is a camera-z limit; along the ray the range to the depth plane is longer, but the nearer
    // sphere is the safe bound.
    const auto voxels = old_segment_voxels(belief, origin, origin + direction * max_depth);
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


StereoFrame random_frame(std::mt19937_64& rng, const World& world) {
  std::uniform_real_distribution<double> unit(0, 1);
  const Eigen::Vector3d size = world.bounds().sizes();
  const auto inside = [&] {
    return Eigen::Vector3d(world.origin() + Eigen::Vector3d(unit(rng) * size.x(), unit(rng) * size.y(), unit(rng) * size.z()));
  };
  StereoFrame frame;
  frame.left_pose = Pose(Eigen::Translation3d(inside()));
  for (int k = 0; k < 400; ++k) {
    Eigen::Vector3d point = inside();
    const double kind = unit(rng);
    if (kind < 0.15) point = world.origin() + ((point - world.origin()) / world.resolution()).array().round().matrix() * world.resolution();  // on voxel corners
    else if (kind < 0.25) point.x() = world.origin().x() + (unit(rng) < 0.5 ? 0 : size.x());  // on a world face
    else if (kind < 0.35) point = frame.left_pose.translation() + (point - frame.left_pose.translation()) * 3;  // beyond the world
    frame.points.push_back(point);
    frame.point_landmarks.push_back(0);
  }
  for (int k = 0; k < 100; ++k)
    frame.free_directions.push_back(Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized());
  return frame;
}

TEST(StereoMapUpdate, TheParallelUpdateIsTheSequentialOneExactly) {
  std::mt19937_64 rng(11);
  for (const bool with_evidence : {true, false}) {
    World parallel(Eigen::Vector3d(-0.3, 0.2, 0), 0.1, {23, 17, 11}, Cell::unknown());
    World sequential(Eigen::Vector3d(-0.3, 0.2, 0), 0.1, {23, 17, 11}, Cell::unknown());
    OccupancyLogOdds parallel_evidence(parallel), sequential_evidence(sequential);
    std::vector<std::uint8_t> scratch;
    for (int k = 0; k < 12; ++k) {
      const StereoFrame frame = random_frame(rng, parallel);
      const MapUpdate a = integrate_frame(parallel, frame, 0.8, with_evidence ? &parallel_evidence : nullptr, &scratch);
      const MapUpdate b = sequential_integrate_frame(sequential, frame, 0.8, with_evidence ? &sequential_evidence : nullptr);
      EXPECT_EQ(a.newly_free, b.newly_free);
      EXPECT_EQ(a.newly_occupied, b.newly_occupied);
      ASSERT_EQ(a.hit_voxels, b.hit_voxels);
      EXPECT_EQ(a.hit_ranges, b.hit_ranges);
    }
    for (int z = 0; z < 11; ++z)
      for (int y = 0; y < 17; ++y)
        for (int x = 0; x < 23; ++x) {
          ASSERT_EQ(parallel.at({x, y, z}), sequential.at({x, y, z})) << x << "," << y << "," << z;
          ASSERT_EQ(parallel_evidence.at(parallel, {x, y, z}), sequential_evidence.at(sequential, {x, y, z}));
        }
    EXPECT_TRUE(std::all_of(scratch.begin(), scratch.end(), [](std::uint8_t m) { return m == 0; }));
  }
}

}  // namespace
}  // namespace vantage::robots
