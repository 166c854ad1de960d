// The modelling's judge against the truth (planners/nbv_modelling/modelling_truth.h): coverage of the true surface
// worked out by hand on small worlds (a belief equal to the truth, one shifted by a voxel, a part two voxels thick
// seen from one side, a stray solid voxel), and the observable surface of a raised plate, whose underside no head
// pose sees.
#include "engine/scene.h"
#include "planners/nbv_modelling/modelling_truth.h"
#include "robots/robot_description.h"
#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

namespace vantage::planners::nbv_modelling {
namespace {

// An 8 × 8 × 8 world at 5 cm, free, with a solid box of voxels [lo, hi); the grid box covers the whole world.
World box_world(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  World world(Eigen::Vector3d::Zero(), 0.05, {8, 8, 8}, Cell::free());
  world.fill(lo, hi, Cell::occupied());
  return world;
}

ModellingParameters whole_world_grid() {
  ModellingParameters p;
  p.grid = Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.4));
  return p;
}

TEST(ModellingTruth, ABeliefEqualToTheTruthObservesItsWholeSurface) {
  // A 4 × 4 × 4 cube: 64 voxels, 8 inside (2 × 2 × 2): 56 surface voxels.
  const World truth = box_world({2, 2, 2}, {6, 6, 6});
  const ModellingScorer scorer(truth, whole_world_grid());
  const World belief = box_world({2, 2, 2}, {6, 6, 6});
  const TrueCoverage c = scorer.coverage(belief);
  EXPECT_EQ(c.surface_voxels, 56);
  EXPECT_EQ(c.observed, 56);
  EXPECT_EQ(c.observed_exact, 56);
  EXPECT_EQ(c.falsely_occupied, 0);
  EXPECT_EQ(c.missed_unknown, 0);
}

TEST(ModellingTruth, ASurfaceOneVoxelOutAlongItsNormalCountsButNotExactly) {
  // The cube's +x face (x = 5) believed one voxel out, at x = 6, and free where it truly is: its 16 voxels are
  // observed (within one voxel along their open face) but not at the exact voxel. The belief's x = 6 layer is
  // 16 falsely occupied voxels, all next to the truth (no false surface).
  const World truth = box_world({2, 2, 2}, {6, 6, 6});
  const ModellingScorer scorer(truth, whole_world_grid());
  World belief = box_world({2, 2, 2}, {5, 6, 6});
  belief.fill({6, 2, 2}, {7, 6, 6}, Cell::occupied());
  const TrueCoverage c = scorer.coverage(belief);
  EXPECT_EQ(c.observed, 56);
  EXPECT_EQ(c.observed_exact, 56 - 16);
  EXPECT_EQ(c.falsely_occupied, 16);
  EXPECT_EQ(c.false_surface, 0);
}

TEST(ModellingTruth, TheFarSideOfAPartTwoVoxelsThickIsNotSeenFromTheNearSide) {
  // A plate two voxels thick (z = 3, 4) of 4 × 4 voxels: all 32 voxels are surface. A belief that holds only the
  // top layer observes its 16 voxels. A bottom voxel has the top layer behind its open face −z, but that is
  // surface too; behind its rim faces (if any) lies another bottom voxel, free in this belief: none of the 16 is
  // observed.
  const World truth = box_world({2, 2, 3}, {6, 6, 5});
  const ModellingScorer scorer(truth, whole_world_grid());
  const World belief = box_world({2, 2, 4}, {6, 6, 5});
  const TrueCoverage c = scorer.coverage(belief);
  EXPECT_EQ(c.surface_voxels, 32);
  EXPECT_EQ(c.observed, 16);
  EXPECT_EQ(c.observed_exact, 16);
  EXPECT_EQ(c.missed_unknown, 0);
}

TEST(ModellingTruth, UnknownVoxelsAreMissedAndAStraySolidIsFalseSurface) {
  // The belief a camera leaves: the cube's inside (2 × 2 × 2) unknown, as no ray reaches it, and here also its
  // top layer (16 voxels, z = 5): those are missed and unknown (the solid one voxel behind them, which would
  // count, is not there). The other 40 surface voxels are observed. One stray solid voxel at (0, 0, 0), with no
  // true solid among its neighbours: false surface.
  const World truth = box_world({2, 2, 2}, {6, 6, 6});
  const ModellingScorer scorer(truth, whole_world_grid());
  World belief = box_world({2, 2, 2}, {6, 6, 6});
  belief.fill({3, 3, 3}, {5, 5, 5}, Cell::unknown());
  belief.fill({2, 2, 5}, {6, 6, 6}, Cell::unknown());
  belief.set({0, 0, 0}, Cell::occupied());
  const TrueCoverage c = scorer.coverage(belief);
  EXPECT_EQ(c.observed, 56 - 16);
  EXPECT_EQ(c.missed_unknown, 16);
  EXPECT_EQ(c.falsely_occupied, 1);
  EXPECT_EQ(c.false_surface, 1);
}

TEST(ModellingTruth, AHitOneVoxelInsideCountsForTheSurfaceVoxelInFrontOfIt) {
  // Stereo noise can put a face's hits one voxel deep: the cube's +x face (x = 5) free in the belief and the
  // voxels behind it (x = 4) solid. The face's 4 centre voxels (y, z in 3..4) have an inside voxel behind them
  // (not surface in the truth): observed. Its 12 rim voxels have surface voxels behind every open face: missed.
  const World truth = box_world({2, 2, 2}, {6, 6, 6});
  const ModellingScorer scorer(truth, whole_world_grid());
  World belief = box_world({2, 2, 2}, {5, 6, 6});
  const TrueCoverage c = scorer.coverage(belief);
  EXPECT_EQ(c.observed, 56 - 12);
  EXPECT_EQ(c.observed_exact, 56 - 16);
}

TEST(ModellingTruth, NoHeadPoseSeesTheUndersideOfARaisedPlate) {
  // A 0.4 × 0.4 × 0.04 m plate at z 0.40–0.44 m on a post (0.08 m square) in the statue's room at 2 cm. The
  // humanoid's head stays between 0.85 m (squatting) and 1.4 m, above the plate: a ray reaching a voxel of the
  // plate's underside from there would have to come up from below the plate. The underside voxels whose only
  // open face looks down (away from the rim and the post) are never observable; the top's are, every one of them
  // (the head looks down on it from 0.8–1.4 m away).
  const std::string scene = "resolution: 0.02\nbounds: {min: [-1.6, -1.6, 0], max: [1.6, 1.6, 1.6]}\ndefault: free\n"
                            "objects:\n"
                            "  - {name: floor, box: {size: [3.2, 3.2, 0.02]}, pose: {position: [0, 0, 0.01]}, label: occupied}\n"
                            "  - {name: post, box: {size: [0.08, 0.08, 0.38]}, pose: {position: [0, 0, 0.21]}, label: occupied}\n"
                            "  - {name: plate, box: {size: [0.40, 0.40, 0.04]}, pose: {position: [0, 0, 0.42]}, label: occupied}\n";
  const World truth = load_scene_text(scene, "plate.yaml");
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  ModellingParameters p;
  p.grid = Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, -0.3, 0.02), Eigen::Vector3d(0.3, 0.3, 0.6));
  auto renderer = backend_factory("embree")(truth);
  const std::vector<std::uint8_t> observable = observable_surface(*renderer, truth, robot, p);
  const auto flag = [&](const Eigen::Vector3i& v) {
    return observable[std::size_t(truth.voxel_index(v))];
  };
  // The plate spans voxels x, y in [70, 90) (centres −0.19 .. 0.19 m), z in {20, 21}; the post x, y in [78, 82).
  int underside = 0, top = 0, top_seen = 0;
  for (int y = 71; y < 89; ++y)
    for (int x = 71; x < 89; ++x) {
      const bool over_post = x >= 78 && x < 82 && y >= 78 && y < 82;
      ASSERT_TRUE(truth.at({x, y, 20}).is_solid() && truth.at({x, y, 21}).is_solid()) << x << " " << y;
      if (!over_post) {
        ++underside;
        EXPECT_EQ(flag({x, y, 20}), 0) << "underside voxel " << x << " " << y;
      }
      ++top;
      top_seen += flag({x, y, 21});
    }
  EXPECT_EQ(underside, 18 * 18 - 16);
  EXPECT_EQ(top_seen, top);
  // The scorer counts them apart: observable_voxels leaves the underside out.
  const ModellingScorer scorer(truth, p, observable);
  const TrueCoverage c = scorer.coverage(truth);
  EXPECT_LE(c.observable_voxels, c.surface_voxels - underside);
  EXPECT_EQ(c.observed_observable, c.observable_voxels);  // the truth as belief observes all of it
}

}  // namespace
}  // namespace vantage::planners::nbv_modelling
