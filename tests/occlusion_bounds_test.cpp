// The occlusion bounds (engine/occlusion_bounds.h) against the exact walk they stand in for, voxel by voxel (so
// that a wrong "visible" and a wrong "hidden" cannot cancel out in a count): every verdict they settle, for single
// centres and for whole bricks, must be centre_visible's answer, and a walk started where they say the segment is
// free must give the answer of a walk from the eye. The cases must also settle many voxels both ways, or the bounds
// would pass by never deciding anything.
#include "engine/occlusion_bounds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "engine/face_mesh.h"
#include "engine/octomap_io.h"
#include "engine/pose_sampling.h"
#include "engine/segment_visibility.h"
#include "tests/backend_test_support.h"

namespace vantage {
namespace {

struct Tally {
  std::uint64_t visible = 0, hidden = 0, unsettled = 0, started_later = 0, bricks_visible = 0, bricks_hidden = 0;
};

// Whether the centre of `voxel` projects into the image seen from the true eye (the candidates' frustum rule,
// less the depth limits, which the bounds do not use).
bool projects_into_image(const World& world, const Camera& camera, const Pose& pose, const Eigen::Vector3i& voxel) {
  const Eigen::Vector3d p = pose.inverse() * world.centre(voxel);
  if (!(p.z() > 0.0)) return false;
  const double u = camera.cx + camera.fx * p.x() / p.z(), v = camera.cy + camera.fy * p.y() / p.z();
  return u >= -0.5 && u < camera.width - 0.5 && v >= -0.5 && v < camera.height - 0.5;
}

// Checks the verdicts of one view for `voxels`, and the brick verdicts of `bricks` (every voxel of a settled one).
void check_view(const World& world, const FaceMesh& occluders, const Camera& camera, const Pose& pose,
                const std::vector<Eigen::Vector3i>& voxels, const std::vector<Eigen::Vector3i>& bricks, Tally& tally) {
  const OcclusionBounds bounds(world, occluders, camera, pose, world.bounds(), camera.far);
  const auto eye = eye_on_lattice(world, pose.translation());
  for (const Eigen::Vector3i& voxel : voxels) {
    if (!projects_into_image(world, camera, pose, voxel)) continue;
    std::uint32_t free_until = 0;
    const auto verdict = bounds.verdict(voxel, &free_until);
    const bool exact = centre_visible(world, eye, voxel);
    if (verdict == OcclusionBounds::Verdict::visible) {
      ++tally.visible;
      EXPECT_TRUE(exact) << "settled visible: " << voxel.transpose();
    } else if (verdict == OcclusionBounds::Verdict::hidden) {
      ++tally.hidden;
      EXPECT_FALSE(exact) << "settled hidden: " << voxel.transpose();
    } else {
      ++tally.unsettled;
      tally.started_later += free_until > 0;
      EXPECT_EQ(centre_visible(world, eye, voxel, free_until), exact)
          << "free until " << free_until << ": " << voxel.transpose();
    }
  }
  for (const Eigen::Vector3i& brick : bricks) {
    const Eigen::Vector3i first = brick * kBrickEdge;
    const Eigen::Vector3i last =
        (first + Eigen::Vector3i::Constant(kBrickEdge - 1)).cwiseMin(world.dims() - Eigen::Vector3i::Ones());
    const auto verdict = bounds.box_verdict(first, last);
    if (verdict == OcclusionBounds::Verdict::unsettled) continue;
    if (verdict == OcclusionBounds::Verdict::visible) {
      ++tally.bricks_visible;
    } else {
      ++tally.bricks_hidden;
    }
    for (int z = first.z(); z <= last.z(); ++z)
      for (int y = first.y(); y <= last.y(); ++y)
        for (int x = first.x(); x <= last.x(); ++x)
          if (projects_into_image(world, camera, pose, {x, y, z})) {
            EXPECT_EQ(centre_visible(world, eye, {x, y, z}), verdict == OcclusionBounds::Verdict::visible)
                << "brick " << brick.transpose() << ", voxel " << Eigen::Vector3i(x, y, z).transpose();
          }
  }
}

TEST(OcclusionBounds, SettleOnlyWhatTheWalkDecidesTheSameWayOnNoisyWorlds) {
  std::mt19937_64 rng(31);
  Tally tally;
  Camera camera = centred_camera(40, 30, 30.0);
  for (int w = 0; w < 3; ++w) {
    const World world = noisy_world(rng, {40, 32, 16}, 0.1, 0.01 + 0.02 * w);
    FaceMesh occluders(FaceSet::occluders);
    occluders.update(world);
    std::vector<Eigen::Vector3i> voxels, bricks;
    for (int z = 0; z < 16; ++z)
      for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 40; ++x) voxels.emplace_back(x, y, z);
    for (int z = 0; z < 2; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) bricks.emplace_back(x, y, z);
    for (const Pose& pose : random_free_poses(world, 10, rng))
      check_view(world, occluders, camera, pose, voxels, bricks, tally);
  }
  EXPECT_GT(tally.visible, tally.unsettled / 20) << tally.unsettled;
  EXPECT_GT(tally.hidden, tally.unsettled / 20) << tally.unsettled;
  EXPECT_GT(tally.started_later, tally.unsettled / 20) << tally.unsettled;
  // (No brick of a noisy world is all one way: the brick verdicts are checked on the stereo map.)
}

TEST(OcclusionBounds, SettleOnlyWhatTheWalkDecidesTheSameWayOnAStereoMadeOctomap) {
  const World world = load_octomap(std::string(VANTAGE_SOURCE_DIR) + "/assets/maps/building_stereo.bt");
  FaceMesh occluders(FaceSet::occluders);
  occluders.update(world);
  std::mt19937_64 rng(32);
  Camera camera = centred_camera(80, 60, 70.0);
  camera.far = 20.0;
  Tally tally;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Pose& pose : random_free_poses(world, 12, rng)) {
    // Voxels along random rays of the view, out to 12 m, and the bricks of some of them.
    std::vector<Eigen::Vector3i> voxels, bricks;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector3d ray = camera.ray_direction(unit(rng) * camera.width - 0.5, unit(rng) * camera.height - 0.5);
      if (const auto voxel = world.voxel_at(pose * (ray * (0.2 + 12.0 * unit(rng))))) {
        voxels.push_back(*voxel);
        if (k % 50 == 0) bricks.push_back(*voxel / kBrickEdge);
      }
    }
    check_view(world, occluders, camera, pose, voxels, bricks, tally);
  }
  EXPECT_GT(tally.visible, 1000u);
  EXPECT_GT(tally.hidden, 1000u);
  EXPECT_GT(tally.started_later, 100u);
  EXPECT_GT(tally.bricks_visible, 10u);
  EXPECT_GT(tally.bricks_hidden, 10u);
}

// Every voxel of a small world as a candidate, and every brick.
void check_all(const World& world, const Camera& camera, const std::vector<Pose>& poses, Tally& tally) {
  FaceMesh occluders(FaceSet::occluders);
  occluders.update(world);
  std::vector<Eigen::Vector3i> voxels, bricks;
  const Eigen::Vector3i dims = world.dims(), brick_dims = world.brick_dims();
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) voxels.emplace_back(x, y, z);
  for (int z = 0; z < brick_dims.z(); ++z)
    for (int y = 0; y < brick_dims.y(); ++y)
      for (int x = 0; x < brick_dims.x(); ++x) bricks.emplace_back(x, y, z);
  for (const Pose& pose : poses) check_view(world, occluders, camera, pose, voxels, bricks, tally);
}

TEST(OcclusionBounds, SettleOnlyWhatTheWalkDecidesTheSameWayAtAGrazingFloor) {
  // The floor's depth across one tile spans a metre, so the cover bound must be the deepest point of the floor in
  // the tile, not the nearest, or unknown voxels standing on the floor in front of it along their own segments
  // would be called hidden.
  Tally tally;
  check_all(grazing_floor_world(), grazing_camera(), grazing_floor_poses(), tally);
  EXPECT_GT(tally.visible, 20u);
  EXPECT_GT(tally.unsettled, 100u);  // the voxels on the floor, which the walk decides
}

TEST(OcclusionBounds, SettleOnlyWhatTheWalkDecidesTheSameWayAtAWallOnABrickBoundary) {
  // The wall's front layer is visible (a solid voxel does not hide itself) though every ray to it crosses the face
  // half a voxel before its centre, so a brick that starts with that layer is not all hidden; what lies behind the
  // wall is.
  Tally tally;
  check_all(wall_on_brick_boundary(), wall_camera(), wall_poses(), tally);
  EXPECT_GT(tally.visible, 100u);
  EXPECT_GT(tally.hidden, 100u);
  EXPECT_GT(tally.bricks_hidden, 0u);
}

}  // namespace
}  // namespace vantage
