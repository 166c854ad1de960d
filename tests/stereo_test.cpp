// The map update from stereo frames: the hard rule and OctoMap's log-odds sensor model, on one row of voxels
// where every ray is a straight walk along x, so the hits and misses of each voxel can be counted by hand.
#include "robots/map_update.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace vantage::robots
