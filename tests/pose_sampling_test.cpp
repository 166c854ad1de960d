#include "engine/error.h"
#include "engine/pose_sampling.h"

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(PoseSampling, PosesLieInFreeVoxelsWithinTheHeightBandAndRepeatBySeed) {
  World world({0, 0, 0}, 0.1, {30, 20, 15});
  world.fill({0, 0, 0}, {15, 20, 15}, Cell::occupied());  // the x < 1.5 half is solid
  PoseSampling sampling;
  sampling.min_height = 0.4;
  sampling.max_height = 0.6;
  const auto poses = sample_free_poses(world, 200, 7, sampling);
  ASSERT_EQ(poses.size(), 200u);
  for (const Pose& pose : poses) {
    EXPECT_GE(pose.translation().x(), 1.5);
    EXPECT_GE(pose.translation().z(), 0.4);
    EXPECT_LE(pose.translation().z(), 0.6);
    EXPECT_NEAR((pose.linear() * Eigen::Vector3d::UnitX()).z(), 0.0, 1e-12);  // no roll
  }
  const auto again = sample_free_poses(world, 200, 7, sampling);
  EXPECT_TRUE(again[199].isApprox(poses[199]));
  EXPECT_FALSE(sample_free_poses(world, 1, 8, sampling)[0].isApprox(poses[0]));
}

TEST(PoseSampling, AWorldWithoutFreeSpaceIsAnError) {
  const World world({0, 0, 0}, 0.1, {10, 10, 10}, Cell::occupied());
  EXPECT_THROW(sample_free_poses(world, 3, 1), InputError);
}

}  // namespace
}  // namespace vantage
