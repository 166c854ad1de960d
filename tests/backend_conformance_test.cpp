// Every backend runs these same cases. Expected values come from geometry worked out here (projections of known
// boxes, ranges of a known wall, analytic segment/plane tests), never from a backend's own output; the random
// worlds compare each backend against the reference traversal.
#include "engine/error.h"
#include "engine/evaluator.h"
#include "engine/octomap_io.h"
#include "engine/pose_sampling.h"
#include "engine/seen_voxels.h"
#include "engine/synthetic_world.h"
#include "engine/view_counting.h"

#include "tests/backend_test_support.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace vantage {
namespace {


// Looking along +x from `position`: image x runs along −y, image y along −z.
Pose looking_along_x(const Eigen::Vector3d& position) { return pose_from_pan_tilt(position, 0.0, 0.0); }

// Voxels [lo, hi) of a world at `resolution` whose origin is (0, 0, 0), given in metres.
void fill_metres(World& world, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Cell cell) {
  const double r = world.resolution();
  world.fill((lo / r).array().round().cast<int>(), (hi / r).array().round().cast<int>(), cell);
}

// Number of integers k with a < k < b.
int integers_strictly_between(double a, double b) { return std::max(0, int(std::ceil(b) - std::floor(a)) - 1); }

class Conformance : public ::testing::TestWithParam<std::string> {
 protected:
  // Backends this machine cannot run (no EGL display) skip with the reason instead of failing.
  std::unique_ptr<Evaluator> evaluator(const World& world) {
    return evaluator_or_null(GetParam(), world, {.threads = 2}, skip_reason_);
  }
  void SetUp() override {
    const World probe({0, 0, 0}, 1.0, {1, 1, 1});
    if (!evaluator(probe)) VANTAGE_SKIP_UNAVAILABLE() << GetParam() << " unavailable: " << skip_reason_;
  }
  std::string skip_reason_;
  ViewCounts evaluate_one(const World& world, const Camera& camera, const Pose& pose,
                          const EvaluateOptions& options = {}) {
    auto counts = evaluator(world)->evaluate(camera, std::span<const Pose>(&pose, 1), options);
    return counts.at(0);
  }
};

// Which backends render through OpenGL is a property of the registry (callers keep a GL evaluator on its own thread
// and report its renderer); it must say so exactly for those whose description names the GL version they made.
TEST_P(Conformance, SaysItRendersThroughGlExactlyWhenItMadeAGlContext) {
  const World world({0, 0, 0}, 1.0, {1, 1, 1});
  const std::string description = evaluator(world)->description();
  EXPECT_EQ(backend_renders_through_gl(GetParam()), description.find("GL 4.") != std::string::npos) << description;
  EXPECT_FALSE(backend_renders_through_gl(GetParam() + "x"));  // names match whole, never by their start
}

TEST_P(Conformance, EmptyWorldIsAllBackground) {
  World world({0, 0, 0}, 0.1, {20, 20, 20});
  const Camera camera = centred_camera();
  const ViewCounts counts = evaluate_one(world, camera, looking_along_x({0.53, 1.02, 0.97}));
  EXPECT_EQ(counts.status, PoseStatus::ok);
  EXPECT_EQ(counts.background_px, std::uint64_t(camera.pixel_count()));
  EXPECT_EQ(counts.occupied_px + counts.unknown_px + counts.landmark_px + counts.out_of_range_px, 0u);
  EXPECT_EQ(counts.unknown_voxels, 0u);
  EXPECT_EQ(counts.weighted_sum, 0.0);
}

TEST_P(Conformance, WallFillsTheViewAtItsDistance) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {3.0, 0, 0}, {3.1, 4, 4}, Cell::occupied());
  const Camera camera = centred_camera(64, 48, 40.0);
  const Pose pose = looking_along_x({1.05, 2.03, 2.04});
  const ViewCounts counts = evaluate_one(world, camera, pose);
  EXPECT_EQ(counts.occupied_px, std::uint64_t(camera.pixel_count()));

  // Every pixel's depth is the wall's distance along the optical axis; its range grows with the ray's slant.
  const LabelImage image = evaluator(world)->render(camera, pose);
  for (int j = 0; j < camera.height; j += 7)
    for (int i = 0; i < camera.width; i += 9) {
      const std::size_t k = std::size_t(j) * camera.width + i;
      ASSERT_EQ(image.classes[k], PixelClass::occupied);
      EXPECT_NEAR(image.depths[k], 1.95, 1e-5);
      EXPECT_NEAR(image.ranges[k], 1.95 * camera.ray_direction(i, j).norm(), 1e-5);
    }
}

TEST_P(Conformance, ZeroNearPlaneCountsEverySurfaceAhead) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {3.0, 0, 0}, {3.1, 4, 4}, Cell::occupied());
  Camera camera = centred_camera(64, 48, 40.0);
  camera.near = 0.0;
  EXPECT_EQ(evaluate_one(world, camera, looking_along_x({1.05, 2.03, 2.04})).occupied_px,
            std::uint64_t(camera.pixel_count()));
}

TEST_P(Conformance, CubeFacingTheCameraCoversTheRectangleItsCornersProject) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {2.0, 1.8, 1.8}, {2.4, 2.2, 2.2}, Cell::occupied());
  const Camera camera = centred_camera();
  const Eigen::Vector3d eye(0.55, 2.0, 2.0);
  // The cube is centred on the optical axis, so its front face (depth 1.45) bounds its silhouette:
  // image x = cx + fx·(2.0 − y)/1.45 for y in [1.8, 2.2], likewise for z.
  const double depth = 2.0 - eye.x();
  const double half = camera.fx * 0.2 / depth;
  const int columns = integers_strictly_between(camera.cx - half, camera.cx + half);
  const int rows = integers_strictly_between(camera.cy - half, camera.cy + half);
  ASSERT_EQ(columns, 14);  // hand check of the formula: i from 25 to 38
  const ViewCounts counts = evaluate_one(world, camera, looking_along_x(eye));
  EXPECT_EQ(counts.occupied_px, std::uint64_t(columns * rows));
  EXPECT_EQ(counts.background_px, std::uint64_t(camera.pixel_count() - columns * rows));
}

// Andrew's monotone chain; points in image coordinates.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Pixels whose centre lies strictly inside the convex hull of the projected corners of the box [lo, hi]: the
// box's silhouette, for a box wholly in front of the camera.
std::uint64_t pixels_covered_by_box(const Camera& camera, const Pose& pose, const Eigen::Vector3d& lo,
                                    const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector2d> corners;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
    const Eigen::Vector3d p = pose.inverse() * corner;
    EXPECT_GT(p.z(), 0.0);
    corners.emplace_back(camera.fx * p.x() / p.z() + camera.cx, camera.fy * p.y() / p.z() + camera.cy);
  }
  const auto hull = convex_hull(corners);
  std::uint64_t inside = 0;
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      bool in = true;
      for (std::size_t e = 0; e < hull.size() && in; ++e) {
        const Eigen::Vector2d a = hull[e], b = hull[(e + 1) % hull.size()];
        in = (b - a).x() * (j - a.y()) - (b - a).y() * (i - a.x()) > 0;
      }
      inside += in;
    }
  return inside;
}

TEST_P(Conformance, ObliqueCubeCoversTheConvexHullOfItsProjectedCorners) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  const Eigen::Vector3d lo(2.2, 2.3, 0.9), hi(2.7, 2.8, 1.4);
  fill_metres(world, lo, hi, Cell::landmark(42));
  const Camera camera = centred_camera(96, 72, 60.0);
  const Pose pose = pose_looking_at({0.77, 1.13, 1.91}, Eigen::Vector3d(2.41, 2.52, 1.17));
  const std::uint64_t inside = pixels_covered_by_box(camera, pose, lo, hi);
  ASSERT_GT(inside, 200u);
  const ViewCounts counts = evaluate_one(world, camera, pose);
  EXPECT_EQ(counts.landmark_px, inside);
  ASSERT_EQ(counts.landmark_px_by_id.size(), 1u);
  EXPECT_EQ(counts.landmark_px_by_id[0], std::make_pair(std::uint16_t(42), inside));
  EXPECT_EQ(counts.distinct_landmarks, 1u);
}

TEST_P(Conformance, LandmarksAreCountedPerIdWithTheMinimumPixelRule) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  // Two landmark boxes and an occupied one, apart from each other in the image.
  const Eigen::Vector3d lo7(2.0, 2.3, 1.8), hi7(2.4, 2.7, 2.2), lo9(2.0, 1.5, 1.8), hi9(2.1, 1.6, 1.9);
  const Eigen::Vector3d lo_occupied(2.0, 1.8, 2.5), hi_occupied(2.4, 2.2, 2.6);
  fill_metres(world, lo7, hi7, Cell::landmark(7));
  fill_metres(world, lo9, hi9, Cell::landmark(9));
  fill_metres(world, lo_occupied, hi_occupied, Cell::occupied());
  const Camera camera = centred_camera();
  const Pose pose = looking_along_x({0.55, 2.0, 2.0});
  const std::uint64_t id7 = pixels_covered_by_box(camera, pose, lo7, hi7);
  const std::uint64_t id9 = pixels_covered_by_box(camera, pose, lo9, hi9);
  const std::uint64_t occupied = pixels_covered_by_box(camera, pose, lo_occupied, hi_occupied);
  ASSERT_GT(id9, 0u);
  ASSERT_GT(id7, id9);
  EvaluateOptions options;
  options.landmark_min_px = std::uint32_t(id9 + 1);  // id 9 has too few pixels to count as seen
  const ViewCounts counts = evaluate_one(world, camera, pose, options);
  EXPECT_EQ(counts.landmark_px, id7 + id9);
  EXPECT_EQ(counts.occupied_px, occupied);
  const std::vector<std::pair<std::uint16_t, std::uint64_t>> expected{{7, id7}, {9, id9}};
  EXPECT_EQ(counts.landmark_px_by_id, expected);
  EXPECT_EQ(counts.distinct_landmarks, 1u);
  // The rule is "at least landmark_min_px": id 7 with exactly that many pixels counts, one more and it does not.
  options.landmark_min_px = std::uint32_t(id7);
  EXPECT_EQ(evaluate_one(world, camera, pose, options).distinct_landmarks, 1u);
  options.landmark_min_px = std::uint32_t(id7 + 1);
  EXPECT_EQ(evaluate_one(world, camera, pose, options).distinct_landmarks, 0u);
}

TEST_P(Conformance, RecognitionRangeAndFarSplitAWallByDistance) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {3.0, 0, 0}, {3.1, 4, 4}, Cell::unknown());
  Camera camera = centred_camera(64, 48, 40.0);
  const Pose pose = looking_along_x({1.05, 2.03, 2.04});
  const double depth = 1.95;
  camera.min_range = 2.0;
  camera.max_range = 2.4;
  std::uint64_t below = 0, beyond = 0;
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const double range = depth * camera.ray_direction(i, j).norm();
      below += range < camera.min_range;
      beyond += range > camera.max_range;
    }
  ASSERT_GT(below, 0u);
  ASSERT_GT(beyond, 0u);
  const ViewCounts counts = evaluate_one(world, camera, pose, {.volumetric = false});
  EXPECT_EQ(counts.out_of_range_px, below + beyond);
  EXPECT_EQ(counts.unknown_px, std::uint64_t(camera.pixel_count()) - below - beyond);

  camera.min_range = 0;
  camera.max_range = std::numeric_limits<double>::infinity();
  camera.far = 1.9;  // the wall lies beyond far: background
  EXPECT_EQ(evaluate_one(world, camera, pose, {.volumetric = false}).background_px,
            std::uint64_t(camera.pixel_count()));
}

TEST_P(Conformance, TheRecognitionRangeIncludesBothEnds) {
  // Binary fractions throughout, so that every backend's float arithmetic meets the limits exactly: an eye at a
  // voxel centre 1.875 m in front of a wall face, and an odd image whose centre pixel's ray is the optical axis.
  World world({0, 0, 0}, 0.25, {16, 16, 16});
  fill_metres(world, {3.0, 0, 0}, {3.25, 4, 4}, Cell::unknown());
  Camera camera = centred_camera(65, 49, 40.0);
  ASSERT_EQ(camera.cx, 32.0);
  ASSERT_EQ(camera.cy, 24.0);
  const Pose pose = looking_along_x({1.125, 2.125, 2.125});
  const double axis_range = 3.0 - 1.125;  // every other pixel's ray is slanted, so its range is longer
  const std::uint64_t all = std::uint64_t(camera.pixel_count());
  camera.max_range = axis_range;  // only the centre pixel, whose range equals max_range, is in range
  ViewCounts counts = evaluate_one(world, camera, pose, {.volumetric = false});
  EXPECT_EQ(counts.unknown_px, 1u);
  EXPECT_EQ(counts.out_of_range_px, all - 1);
  camera.max_range = std::numeric_limits<double>::infinity();
  camera.min_range = axis_range;  // every pixel, the centre one at exactly min_range
  counts = evaluate_one(world, camera, pose, {.volumetric = false});
  EXPECT_EQ(counts.unknown_px, all);
  EXPECT_EQ(counts.out_of_range_px, 0u);
}

TEST_P(Conformance, NearPlaneInsideAWallSeesItsBackFace) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {3.0, 0, 0}, {3.1, 4, 4}, Cell::occupied());
  Camera camera = centred_camera(64, 48, 40.0);
  const Pose pose = looking_along_x({1.05, 2.03, 2.04});
  camera.near = 2.0;  // between the front face (depth 1.95) and the back face (2.05)
  const LabelImage image = evaluator(world)->render(camera, pose);
  EXPECT_EQ(std::count(image.classes.begin(), image.classes.end(), PixelClass::occupied), camera.pixel_count());
  EXPECT_NEAR(image.depths[0], 2.05, 1e-5);
  camera.near = 2.1;  // past the wall: only the world's edge, so background
  EXPECT_EQ(evaluate_one(world, camera, pose).background_px, std::uint64_t(camera.pixel_count()));
}

TEST_P(Conformance, VolumetricCountsOnAHandCountableWorld) {
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  // A 3×3×3 block of unknown voxels ahead of the camera, all 27 centres well inside the view.
  fill_metres(world, {2.0, 1.4, 1.4}, {2.3, 1.7, 1.7}, Cell::unknown());
  Camera camera = centred_camera(64, 48, 40.0);
  const Eigen::Vector3d eye(0.52, 1.52, 1.55);
  const Pose pose = looking_along_x(eye);
  EXPECT_EQ(evaluate_one(world, camera, pose).unknown_voxels, 27u);

  // A thin occupied plate at x in [1.0, 1.1) covering y < 1.5: y is linear along a segment, so the segment to a
  // centre crosses the plate exactly when it is below y = 1.5 at x = 1.0 or at x = 1.1.
  fill_metres(world, {1.0, 0.0, 0.0}, {1.1, 1.5, 3.0}, Cell::occupied());
  int visible = 0;
  double gaussian = 0.0;
  camera.min_range = 1.0;
  camera.max_range = 2.2;
  for (int x = 20; x < 23; ++x)
    for (int y = 14; y < 17; ++y)
      for (int z = 14; z < 17; ++z) {
        const Eigen::Vector3d c = world.centre({x, y, z});
        const double range = (c - eye).norm();
        if (range < camera.min_range || range > camera.max_range) continue;
        auto y_at = [&](double plane_x) { return eye.y() + (c.y() - eye.y()) * (plane_x - eye.x()) / (c.x() - eye.x()); };
        if (y_at(1.0) < 1.5 || y_at(1.1) < 1.5) continue;
        ++visible;
        const double m = 1.6, sigma = 0.6;
        gaussian += std::exp(-(range - m) * (range - m) / (2 * sigma * sigma));
      }
  ASSERT_GT(visible, 3);
  ASSERT_LT(visible, 27);
  const ViewCounts counts = evaluate_one(world, camera, pose, {.range_weighting = RangeWeighting::gaussian});
  EXPECT_EQ(counts.unknown_voxels, std::uint64_t(visible));
  EXPECT_NEAR(counts.weighted_sum, gaussian, 1e-9);
}

TEST_P(Conformance, WithoutOcclusionEveryVoxelInViewAndRangeCounts) {
  // The block and plate of VolumetricCountsOnAHandCountableWorld: the plate hides part of the block, which
  // counts again once occlusion is off; the range limits still apply.
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  fill_metres(world, {2.0, 1.4, 1.4}, {2.3, 1.7, 1.7}, Cell::unknown());
  fill_metres(world, {1.0, 0.0, 0.0}, {1.1, 1.5, 3.0}, Cell::occupied());
  Camera camera = centred_camera(64, 48, 40.0);
  camera.min_range = 1.0;
  camera.max_range = 1.65;  // the block's centres lie 1.53 to 1.74 m away: the range cuts some
  const Eigen::Vector3d eye(0.52, 1.52, 1.55);
  const double m = (camera.min_range + camera.max_range) / 2, sigma = (camera.max_range - camera.min_range) / 2;
  int in_range = 0;
  double gaussian = 0.0;
  for (int x = 20; x < 23; ++x)
    for (int y = 14; y < 17; ++y)
      for (int z = 14; z < 17; ++z) {
        const double range = (world.centre({x, y, z}) - eye).norm();
        if (range < camera.min_range || range > camera.max_range) continue;
        ++in_range;
        gaussian += std::exp(-(range - m) * (range - m) / (2 * sigma * sigma));
      }
  ASSERT_GT(in_range, 3);
  ASSERT_LT(in_range, 27);
  const EvaluateOptions options{.range_weighting = RangeWeighting::gaussian, .occlusion = false};
  const ViewCounts bound = evaluate_one(world, camera, looking_along_x(eye), options);
  EXPECT_EQ(bound.unknown_voxels, std::uint64_t(in_range));
  EXPECT_NEAR(bound.weighted_sum, gaussian, 1e-9);
  const ViewCounts occluded = evaluate_one(world, camera, looking_along_x(eye), {.range_weighting = RangeWeighting::gaussian});
  EXPECT_LT(occluded.unknown_voxels, bound.unknown_voxels);
}

TEST_P(Conformance, WeightLayerSumsVisibleWeightedVoxelsIncludingSolidOnes) {
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  fill_metres(world, {2.0, 1.4, 1.4}, {2.1, 1.7, 1.7}, Cell::occupied());  // a 1×3×3 plate facing the camera
  const Camera camera = centred_camera(64, 48, 40.0);
  const Pose pose = looking_along_x({0.52, 1.55, 1.55});
  world.set_weight({20, 15, 15}, 0.5f);   // on the plate: visible (a solid voxel does not hide itself)
  world.set_weight({21, 15, 15}, 0.25f);  // behind the plate: hidden
  world.set_weight({15, 15, 15}, 0.125f); // free voxel in front: visible
  const ViewCounts counts = evaluate_one(world, camera, pose);
  EXPECT_DOUBLE_EQ(counts.weighted_sum, 0.625);
  EXPECT_EQ(counts.unknown_voxels, 0u);
}

TEST_P(Conformance, ASolidVoxelClippedJustBeforeTheCandidateHidesIt) {
  // The segment to the unknown voxel C = (20, 15, 15), centre (2.05, 1.55, 1.55), passes η = 2e-5 m above C's edge
  // x = 2.0, y = 1.5: with y − 1.5 = η + (x − 2)·(0.05 − η)/0.05 it rises through y = 1.5 at x = 2 − 2.0e-5, so it
  // runs through the voxel S = (19, 15, 15) for 2.8e-5 m (3e-4 of a voxel) just before entering C, and through
  // voxels of y < 1.5 (all free) before that. S solid hides C; S free does not.
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  const double eta = 2e-5;
  const Eigen::Vector3d eye(1.0, 0.5 + 21 * eta, 1.55), centre(2.05, 1.55, 1.55);  // eye = (2, 1.5 + η) − 20·(C − that)
  world.fill({20, 15, 15}, {21, 16, 16}, Cell::unknown());
  const Camera camera = centred_camera(64, 48, 40.0);
  const Pose pose = pose_looking_at(eye, centre);
  EXPECT_EQ(evaluate_one(world, camera, pose).unknown_voxels, 1u);
  world.fill({19, 15, 15}, {20, 16, 16}, Cell::occupied());
  EXPECT_EQ(evaluate_one(world, camera, pose).unknown_voxels, 0u);
}

TEST_P(Conformance, WithoutPixelCountsOnlyTheVolumetricFieldsAndStatusAreFilled) {
  // The hand-countable block of VolumetricCountsOnAHandCountableWorld (27 unknown voxels in view, one weighted)
  // in front of a wall, and a second pose inside the wall, which cannot see.
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  fill_metres(world, {2.0, 1.4, 1.4}, {2.3, 1.7, 1.7}, Cell::unknown());
  fill_metres(world, {2.8, 0.0, 0.0}, {2.9, 3.0, 3.0}, Cell::occupied());
  world.set_weight({21, 15, 15}, 0.5f);
  const Camera camera = centred_camera(64, 48, 40.0);
  const std::vector<Pose> poses{looking_along_x({0.52, 1.52, 1.55}), looking_along_x({2.85, 1.5, 1.5})};
  const auto counts = evaluator(world)->evaluate(camera, poses, {.pixel_counts = false});
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts[0].status, PoseStatus::ok);
  EXPECT_EQ(counts[0].unknown_voxels, 27u);
  EXPECT_DOUBLE_EQ(counts[0].weighted_sum, 0.5);
  EXPECT_EQ(counts[0].unknown_px + counts[0].occupied_px + counts[0].landmark_px + counts[0].background_px +
                counts[0].out_of_range_px,
            0u);
  EXPECT_TRUE(counts[0].landmark_px_by_id.empty());
  EXPECT_EQ(counts[1].status, PoseStatus::inside_occupied);
  // With pixel counts on, the same pose sees the block's faces and the wall beside them.
  const ViewCounts full = evaluate_one(world, camera, poses[0]);
  EXPECT_EQ(full.unknown_voxels, 27u);
  EXPECT_GT(full.unknown_px, 0u);
  EXPECT_GT(full.occupied_px, 0u);
}

TEST_P(Conformance, PosesThatCannotSeeGetTheirStatusAndTheBatchGoesOn) {
  World world({0, 0, 0}, 0.1, {20, 20, 20});
  fill_metres(world, {1.0, 0, 0}, {1.2, 2, 2}, Cell::occupied());
  fill_metres(world, {1.5, 0, 0}, {1.7, 2, 2}, Cell::unknown());
  const Camera camera = centred_camera();
  Pose skewed = looking_along_x({0.5, 1.0, 1.0});
  skewed.linear() *= 1.5;
  const std::vector<Pose> poses{looking_along_x({1.1, 1.0, 1.0}), looking_along_x({1.6, 1.0, 1.0}),
                                looking_along_x({5.0, 1.0, 1.0}), skewed, looking_along_x({0.5, 1.0, 1.0})};
  const auto counts = evaluator(world)->evaluate(camera, poses);
  ASSERT_EQ(counts.size(), poses.size());
  EXPECT_EQ(counts[0].status, PoseStatus::inside_occupied);
  EXPECT_EQ(counts[1].status, PoseStatus::inside_unknown);
  EXPECT_EQ(counts[2].status, PoseStatus::outside_world);
  EXPECT_EQ(counts[3].status, PoseStatus::invalid_pose);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(counts[k].background_px + counts[k].occupied_px, 0u) << k;
  EXPECT_EQ(counts[4].status, PoseStatus::ok);
  EXPECT_EQ(counts[4].occupied_px, std::uint64_t(camera.pixel_count()));  // the wall at x = 1 fills the view
}



TEST_P(Conformance, AgreesWithTheReferenceOnRandomWorlds) {
  if (GetParam() == "reference") GTEST_SKIP() << "the reference is the oracle";
  std::mt19937_64 rng(20261212);
  std::uint64_t pixels = 0, same = 0;
  for (int w = 0; w < 4; ++w) {
    const World world = random_room(rng);
    const auto poses = random_free_poses(world, 12, rng);
    Camera camera = centred_camera(64, 48, 45.0);
    camera.near = 0.05;
    camera.min_range = 0.2;
    camera.max_range = 2.5;
    auto reference = make_evaluator("reference", world, {.threads = 2});
    auto backend = evaluator(world);
    for (const Pose& pose : poses) {
      const LabelImage a = reference->render(camera, pose), b = backend->render(camera, pose);
      for (std::size_t k = 0; k < a.classes.size(); ++k)
        same += a.classes[k] == b.classes[k] && a.landmark_ids[k] == b.landmark_ids[k];
      pixels += a.classes.size();
    }
    const auto expected = reference->evaluate(camera, poses), actual = backend->evaluate(camera, poses);
    for (std::size_t p = 0; p < poses.size(); ++p) {
      auto close = [](std::uint64_t a, std::uint64_t b) {
        return double(std::max(a, b) - std::min(a, b)) <= std::max(1.0, 0.001 * double(a));
      };
      EXPECT_TRUE(close(expected[p].unknown_px, actual[p].unknown_px)) << w << "/" << p;
      EXPECT_TRUE(close(expected[p].occupied_px, actual[p].occupied_px)) << w << "/" << p;
      EXPECT_TRUE(close(expected[p].landmark_px, actual[p].landmark_px)) << w << "/" << p;
      EXPECT_TRUE(close(expected[p].background_px, actual[p].background_px)) << w << "/" << p;
      EXPECT_TRUE(close(expected[p].out_of_range_px, actual[p].out_of_range_px)) << w << "/" << p;
      // The volumetric rule is exact (engine/segment_visibility.h): the same voxels in every backend.
      EXPECT_EQ(expected[p].unknown_voxels, actual[p].unknown_voxels) << w << "/" << p;
      EXPECT_NEAR(expected[p].weighted_sum, actual[p].weighted_sum, 1e-9 * std::max(1.0, expected[p].weighted_sum))
          << w << "/" << p;
    }
  }
  EXPECT_GE(double(same) / double(pixels), 0.999) << same << " of " << pixels << " pixels agree";
}

TEST_P(Conformance, VolumetricCountsEqualTheReferenceOnAStereoMadeOctomap) {
  // assets/maps/building_stereo.bt (scripts/make_stereo_map.sh): noisy simulated stereo integrated at 5 cm, with
  // ragged surfaces, speckle and large unobserved regions, where segments graze voxel edges everywhere.
  if (GetParam() == "reference") GTEST_SKIP() << "the reference is the oracle (tests/volumetric_oracle_test.cpp)";
  const World world = load_octomap(std::string(VANTAGE_SOURCE_DIR) + "/assets/maps/building_stereo.bt");
  std::mt19937_64 rng(18);
  const auto poses = random_free_poses(world, 16, rng);
  Camera camera = centred_camera(80, 60, 70.0);
  camera.near = 0.05;
  auto reference = make_evaluator("reference", world, {.threads = 2});
  auto backend = evaluator(world);
  std::uint64_t total = 0;
  for (const double max_range : {std::numeric_limits<double>::infinity(), 6.0}) {
    camera.min_range = std::isfinite(max_range) ? 0.3 : 0.0;
    camera.max_range = max_range;
    const EvaluateOptions options{
        .range_weighting = std::isfinite(max_range) ? RangeWeighting::gaussian : RangeWeighting::none,
        .pixel_counts = false};
    const auto expected = reference->evaluate(camera, poses, options), actual = backend->evaluate(camera, poses, options);
    for (std::size_t p = 0; p < poses.size(); ++p) {
      EXPECT_EQ(expected[p].unknown_voxels, actual[p].unknown_voxels) << max_range << "/" << p;
      EXPECT_NEAR(expected[p].weighted_sum, actual[p].weighted_sum, 1e-9 * std::max(1.0, expected[p].weighted_sum))
          << max_range << "/" << p;
      total += expected[p].unknown_voxels;
    }
  }
  EXPECT_GT(total, 10000u);
}

TEST_P(Conformance, MarginalCountsEqualTheReferenceOnAStereoMadeOctomap) {
  // The marginal counts (EvaluateOptions::seen) on the same ragged map, with a recognition range and its weighting
  // so that the weighted sums are marginal too. The set the backend's own views build must be the union of what the
  // reference's views list as counted, voxel for voxel; what each further pose adds must be the reference's full
  // count less the voxels of that union among those it lists.
  if (GetParam() == "reference") GTEST_SKIP() << "the reference is the oracle (tests/volumetric_oracle_test.cpp)";
  World world = load_octomap(std::string(VANTAGE_SOURCE_DIR) + "/assets/maps/building_stereo.bt");
  std::mt19937_64 rng(24);
  const auto poses = random_free_poses(world, 12, rng);
  // Weights (the map has none) on a third of the unknown voxels, so that weighted_sum is not unknown_voxels.
  for (int z = 0; z < world.dims().z(); ++z)
    for (int y = 0; y < world.dims().y(); ++y)
      for (int x = (y + z) % 3; x < world.dims().x(); x += 3)
        if (world.at({x, y, z}).label == Label::unknown) world.set_weight({x, y, z}, float(1 + (x + 2 * y + 3 * z) % 5));
  const std::vector<Pose> taken(poses.begin(), poses.begin() + 4), scored(poses.begin() + 4, poses.end());
  Camera camera = centred_camera(80, 60, 70.0);
  camera.near = 0.05;
  camera.min_range = 0.3;
  camera.max_range = 6.0;
  const EvaluateOptions options{.range_weighting = RangeWeighting::gaussian, .pixel_counts = false};
  auto reference = make_evaluator("reference", world, {.threads = 2});
  auto backend = evaluator(world);

  SeenVoxels backend_seen(world), listed_union(world);
  add_seen(backend_seen, *backend, camera, taken, options);
  EvaluateOptions listing = options;
  listing.list_counted = true;
  for (const ViewCounts& view : reference->evaluate(camera, taken, listing))
    for (const Eigen::Vector3i& voxel : view.counted_voxels) {
      listed_union.insert(voxel);
      ASSERT_TRUE(backend_seen.contains(voxel)) << "voxel " << voxel.transpose() << " counted by the reference";
    }
  EXPECT_EQ(backend_seen.size(), listed_union.size());  // with the subset check above: the same set
  ASSERT_GT(listed_union.size(), 1000u);

  EvaluateOptions marginal = options;
  marginal.seen = &backend_seen;
  const auto actual = backend->evaluate(camera, scored, marginal);
  const auto full = reference->evaluate(camera, scored, listing);
  std::int64_t left_out = 0;
  for (std::size_t p = 0; p < scored.size(); ++p) {
    ASSERT_EQ(actual[p].status, full[p].status) << "pose " << p;
    std::uint64_t unknown = 0;
    double weighted = 0.0;
    for (const Eigen::Vector3i& voxel : full[p].counted_voxels) {
      if (listed_union.contains(voxel)) continue;
      unknown += world.at(voxel).label == Label::unknown;
      const Eigen::Vector3d centre = world.centre(voxel);
      weighted += double(world.weight(voxel)) *
                  recognition_weight(camera.min_range, camera.max_range, (centre - scored[p].translation()).norm());
    }
    EXPECT_EQ(actual[p].unknown_voxels, unknown) << "pose " << p;
    EXPECT_NEAR(actual[p].weighted_sum, weighted, 1e-9 * std::max(1.0, weighted)) << "pose " << p;
    EXPECT_LE(actual[p].unknown_voxels, full[p].unknown_voxels) << "pose " << p;
    left_out += std::int64_t(full[p].unknown_voxels) - std::int64_t(actual[p].unknown_voxels);
  }
  EXPECT_GT(left_out, 100);  // the scored views overlap the taken ones: the seen set changes their counts
}

TEST_P(Conformance, PicksUpWorldChangesBetweenBatches) {
  World world({0, 0, 0}, 0.1, {40, 40, 40});
  fill_metres(world, {3.0, 0, 0}, {3.1, 4, 4}, Cell::occupied());
  const Camera camera = centred_camera();
  const std::vector<Pose> poses{looking_along_x({0.55, 2.0, 2.0})};
  auto backend = evaluator(world);
  EXPECT_EQ(backend->evaluate(camera, poses)[0].occupied_px, std::uint64_t(camera.pixel_count()));
  // The same cube as CubeFacingTheCamera..., added after the first batch, now hides part of the wall.
  fill_metres(world, {2.0, 1.8, 1.8}, {2.4, 2.2, 2.2}, Cell::landmark(3));
  const auto counts = backend->evaluate(camera, poses)[0];
  EXPECT_EQ(counts.landmark_px, 14u * 14u);
  EXPECT_EQ(counts.occupied_px, std::uint64_t(camera.pixel_count()) - 14u * 14u);
  // And removing it restores the wall.
  fill_metres(world, {2.0, 1.8, 1.8}, {2.4, 2.2, 2.2}, Cell::free());
  EXPECT_EQ(backend->evaluate(camera, poses)[0].occupied_px, std::uint64_t(camera.pixel_count()));
}

TEST_P(Conformance, LargeMostlyUniformWorldLoadsSparselyAndEvaluates) {
  // 100 × 100 × 5 m at 5 cm = 400 M voxels; unknown above a free layer around the robot.
  World world({0, 0, 0}, 0.05, {2000, 2000, 100}, Cell::unknown());
  world.fill({900, 900, 0}, {1100, 1100, 40}, Cell::free());
  world.fill({900, 900, 0}, {1100, 1100, 1}, Cell::occupied());  // floor
  EXPECT_LT(world.memory_bytes(), std::size_t(64) << 20);
  Camera camera = centred_camera();
  camera.max_range = 4.0;
  const Pose pose = pose_from_pan_tilt({50.0, 50.0, 1.0}, 0.3, 0.2);
  const ViewCounts counts = evaluate_one(world, camera, pose, {.volumetric = false});
  EXPECT_EQ(counts.status, PoseStatus::ok);
  EXPECT_EQ(counts.unknown_px + counts.occupied_px + counts.out_of_range_px + counts.background_px,
            std::uint64_t(camera.pixel_count()));
  EXPECT_GT(counts.occupied_px, 0u);  // the floor, ahead and below
  EXPECT_GT(counts.out_of_range_px, 0u);  // the unknown wall 5 m ahead is beyond max_range
}

// Point visibility. A hand-built world, eye and points; the flags worked out from the geometry below.
TEST_P(Conformance, PointVisibilityOnAHandBuiltWall) {
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  fill_metres(world, {1.5, 0.0, 1.0}, {1.6, 3.0, 2.0}, Cell::occupied());  // a wall across the view, voxels x = 15
  fill_metres(world, {0.3, 1.4, 1.4}, {0.4, 1.7, 1.7}, Cell::occupied());  // a block behind the camera
  const Camera camera = centred_camera(64, 48, 40.0);  // u = 31.5 + 40·(eye.y − y)/(x − eye.x), in view for u < 63.5
  const Eigen::Vector3d eye(0.52, 1.52, 1.55);
  struct Case {
    const char* what;
    Eigen::Vector3d point;
    std::uint8_t in_view, hidden;
  };
  // Each point's voxel centre has y = z = 1.55 (or as noted); along the segment y = 1.52 + (c.y − 1.52)·s with
  // s = (x − 0.52)/(c.x − 0.52), z = 1.55 (or as noted).
  const std::vector<Case> cases{
      // Voxel (10, 15, 15), centre x = 1.05: the segment stays in free space before the wall. u = 31.5.
      {"in front of the wall", {1.03, 1.52, 1.55}, 1, 0},
      // Voxel (20, 15, 15), centre x = 2.05: at x = 1.5, y = 1.52 + 0.03·0.98/1.53 = 1.539, inside the wall.
      // u = 31.5 + 40·0.01/1.52 = 31.8.
      {"behind the wall", {2.04, 1.51, 1.56}, 1, 1},
      // Voxel (15, 15, 15), a wall voxel: the segment enters it at x = 1.5 (y = 1.5485, z = 1.55), straight from
      // the free voxel (14, 15, 15); its own voxel does not hide it.
      {"on the wall", {1.55, 1.53, 1.57}, 1, 0},
      // Voxel (20, 2, 15), centre (2.05, 0.25, 1.55): at x = 1.5, s = 0.98/1.53, y = 1.52 − 1.27·s = 0.707, inside
      // the wall. u = 31.5 + 40·1.28/1.52 = 65.2: right of the image.
      {"beside the image, behind the wall", {2.04, 0.24, 1.56}, 0, 1},
      // Voxel (1, 15, 15), centre x = 0.15, behind the camera (depth −0.38): through x in [0.3, 0.4) the segment
      // has y in [1.530, 1.538], inside the block.
      {"behind the camera, behind the block", {0.14, 1.53, 1.54}, 0, 1},
      // Voxel (1, 25, 5), centre (0.15, 2.55, 0.55): through x in [0.3, 0.4), y > 1.85, clear of the block; the
      // wall lies ahead of the camera, not behind.
      {"behind the camera, in the open", {0.14, 2.5, 0.5}, 0, 0},
      // In front of the camera and on the optical axis, but beyond the world's box [0, 3)³ (or below it).
      {"beyond the world", {3.2, 1.52, 1.55}, 0, 0},
      {"below the world", {1.0, 1.52, -0.05}, 0, 0},
  };
  std::vector<Eigen::Vector3d> points;
  for (const Case& c : cases) points.push_back(c.point);
  const std::vector<Pose> poses{looking_along_x(eye), looking_along_x({1.55, 1.25, 1.55}),
                                looking_along_x({3.5, 1.5, 1.5})};
  const auto result = evaluator(world)->point_visibility(camera, poses, points);
  ASSERT_EQ(result.size(), poses.size());
  EXPECT_EQ(result[0].status, PoseStatus::ok);
  ASSERT_EQ(result[0].in_view.size(), cases.size());
  ASSERT_EQ(result[0].hidden.size(), cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(result[0].in_view[k], cases[k].in_view) << cases[k].what;
    EXPECT_EQ(result[0].hidden[k], cases[k].hidden) << cases[k].what;
  }
  // Poses that cannot see: their status, and every flag 0.
  EXPECT_EQ(result[1].status, PoseStatus::inside_occupied);
  EXPECT_EQ(result[2].status, PoseStatus::outside_world);
  for (std::size_t p = 1; p < 3; ++p) {
    EXPECT_EQ(result[p].in_view, std::vector<std::uint8_t>(cases.size(), 0)) << p;
    EXPECT_EQ(result[p].hidden, std::vector<std::uint8_t>(cases.size(), 0)) << p;
  }
}

// Points spread over the world's box widened by `margin` on every side, so that some fall outside it.
std::vector<Eigen::Vector3d> random_points(const World& world, int count, double margin, std::mt19937_64& rng) {
  const Eigen::AlignedBox3d bounds = world.bounds();
  const Eigen::Vector3d lo = bounds.min() - Eigen::Vector3d::Constant(margin);
  const Eigen::Vector3d size = bounds.sizes() + Eigen::Vector3d::Constant(2 * margin);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k)
    points.push_back(lo + size.cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng))));
  return points;
}

// Poses that cannot see, as far as the world has the voxels: in a solid voxel, in an unknown one, outside the
// world, and with a scaled rotation.
std::vector<Pose> poses_that_cannot_see(const World& world) {
  std::vector<Pose> poses;
  bool solid = false, unknown = false;
  const Eigen::Vector3i dims = world.dims();
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Cell cell = world.at({x, y, z});
        if ((cell.is_solid() && !solid) || (cell.label == Label::unknown && !unknown)) {
          poses.push_back(pose_from_pan_tilt(world.centre({x, y, z}), 0.4, 0.1));
          (cell.is_solid() ? solid : unknown) = true;
        }
      }
  poses.push_back(pose_from_pan_tilt(world.bounds().max() + Eigen::Vector3d::Constant(0.5), 0.0, 0.0));
  Pose skewed = pose_from_pan_tilt(world.bounds().center(), 0.0, 0.0);
  skewed.linear() *= 1.5;
  poses.push_back(skewed);
  return poses;
}

// True when the segment from `a` to `b` passes through the interior of the box [lo, hi] (slab test).
bool segment_crosses_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& lo,
                         const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double d = b[axis] - a[axis];
    if (d == 0.0) {
      if (a[axis] <= lo[axis] || a[axis] >= hi[axis]) return false;
      continue;
    }
    double ta = (lo[axis] - a[axis]) / d, tb = (hi[axis] - a[axis]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

// Checks `actual` of every pose against the definitions worked out independently here: the pose's status from its
// voxel, in_view from the pinhole projection of the point, and (for the first `brute_force_points` points) hidden
// from a slab test of the segment against every solid voxel other than the point's own.
void expect_point_visibility_by_definition(const World& world, const Camera& camera, std::span<const Pose> poses,
                                           std::span<const Eigen::Vector3d> points,
                                           const std::vector<PointVisibility>& actual, std::size_t brute_force_points,
                                           const std::string& where) {
  ASSERT_EQ(actual.size(), poses.size()) << where;
  std::size_t wrong_view = 0, wrong_hidden = 0, checked_hidden = 0;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const Pose& pose = poses[p];
    const auto eye_voxel = world.voxel_at(pose.translation());
    const bool rigid = pose.linear().allFinite() && (pose.linear().transpose() * pose.linear())
                                                        .isApprox(Eigen::Matrix3d::Identity(), 1e-6);
    const bool can_see = rigid && eye_voxel && world.at(*eye_voxel).is_free();
    EXPECT_EQ(actual[p].status == PoseStatus::ok, can_see) << where << " pose " << p;
    ASSERT_EQ(actual[p].in_view.size(), points.size()) << where;
    ASSERT_EQ(actual[p].hidden.size(), points.size()) << where;
    const Eigen::Isometry3d camera_T_world = pose.inverse();
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto voxel = world.voxel_at(points[k]);
      std::uint8_t in_view = 0;
      if (can_see && voxel) {
        const Eigen::Vector3d c = camera_T_world * points[k];
        const double u = camera.fx * c.x() / c.z() + camera.cx, v = camera.fy * c.y() / c.z() + camera.cy;
        in_view = c.z() >= camera.near && c.z() <= camera.far && u >= -0.5 && u < camera.width - 0.5 &&
                  v >= -0.5 && v < camera.height - 0.5;
      }
      wrong_view += actual[p].in_view[k] != in_view;
      if (!can_see || !voxel) {
        wrong_hidden += actual[p].hidden[k] != 0;
        continue;
      }
      if (k >= brute_force_points) continue;
      const Eigen::Vector3d a = pose.translation(), b = world.centre(*voxel);
      const double r = world.resolution();
      const Eigen::Vector3d half = Eigen::Vector3d::Constant(r / 2);
      const Eigen::Vector3i lo = *world.voxel_at(a.cwiseMin(b)), hi = *world.voxel_at(a.cwiseMax(b));
      bool hidden = false;
      for (int z = lo.z(); z <= hi.z() && !hidden; ++z)
        for (int y = lo.y(); y <= hi.y() && !hidden; ++y)
          for (int x = lo.x(); x <= hi.x() && !hidden; ++x) {
            const Eigen::Vector3i w(x, y, z);
            if (w == *voxel || !world.at(w).is_solid()) continue;
            hidden = segment_crosses_box(a, b, world.centre(w) - half, world.centre(w) + half);
          }
      wrong_hidden += actual[p].hidden[k] != std::uint8_t(hidden);
      ++checked_hidden;
    }
  }
  EXPECT_EQ(wrong_view, 0u) << where;
  EXPECT_EQ(wrong_hidden, 0u) << where << ", of " << checked_hidden << " checked by brute force";
}

// Both flag vectors and the status of every pose, exactly; the first few differences are named.
void expect_same_point_visibility(const std::vector<PointVisibility>& expected,
                                  const std::vector<PointVisibility>& actual, std::span<const Eigen::Vector3d> points,
                                  const std::string& where) {
  ASSERT_EQ(actual.size(), expected.size()) << where;
  std::size_t differences = 0;
  for (std::size_t p = 0; p < expected.size(); ++p) {
    EXPECT_EQ(actual[p].status, expected[p].status) << where << " pose " << p;
    ASSERT_EQ(actual[p].in_view.size(), points.size()) << where;
    ASSERT_EQ(actual[p].hidden.size(), points.size()) << where;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (actual[p].in_view[k] == expected[p].in_view[k] && actual[p].hidden[k] == expected[p].hidden[k]) continue;
      if (++differences <= 5)
        ADD_FAILURE() << where << " pose " << p << " point " << k << " (" << points[k].transpose()
                      << "): in_view " << int(actual[p].in_view[k]) << " vs " << int(expected[p].in_view[k])
                      << ", hidden " << int(actual[p].hidden[k]) << " vs " << int(expected[p].hidden[k]);
    }
  }
  EXPECT_EQ(differences, 0u) << where;
}

// Not a degenerate sample: points in view and out of it, hidden and not, among those the poses can see.
void expect_both_outcomes_common(const std::vector<PointVisibility>& result, const std::string& where) {
  std::size_t flags = 0, in_view = 0, hidden = 0;
  for (const PointVisibility& pose : result) {
    if (pose.status != PoseStatus::ok) continue;
    flags += pose.in_view.size();
    in_view += std::size_t(std::count(pose.in_view.begin(), pose.in_view.end(), 1));
    hidden += std::size_t(std::count(pose.hidden.begin(), pose.hidden.end(), 1));
  }
  EXPECT_GT(in_view, flags / 100) << where;
  EXPECT_LT(in_view, flags - flags / 100) << where;
  EXPECT_GT(hidden, flags / 20) << where;
  EXPECT_LT(hidden, flags - flags / 20) << where;
}

Camera point_visibility_camera() {
  Camera camera = centred_camera(64, 48, 45.0);
  camera.near = 0.05;
  camera.far = 2.5;  // cuts some of the room's points off
  camera.min_range = 0.2;  // the recognition range plays no part in in_view
  camera.max_range = 1.0;
  return camera;
}

TEST_P(Conformance, PointVisibilityEqualsTheReferenceOnRandomRooms) {
  std::mt19937_64 rng(20270101);
  const Camera camera = point_visibility_camera();
  for (int w = 0; w < 3; ++w) {
    const World world = random_room(rng);
    std::vector<Pose> poses = random_free_poses(world, 16, rng);
    for (const Pose& pose : poses_that_cannot_see(world)) poses.insert(poses.begin() + 3 * w, pose);
    const std::vector<Eigen::Vector3d> points = random_points(world, 3000, 0.3, rng);
    const auto actual = evaluator(world)->point_visibility(camera, poses, points);
    const std::string where = "room " + std::to_string(w);
    expect_point_visibility_by_definition(world, camera, poses, points, actual, 200, where);
    expect_both_outcomes_common(actual, where);
    if (GetParam() != "reference")
      expect_same_point_visibility(make_evaluator("reference", world, {.threads = 2})->point_visibility(camera, poses,
                                                                                                      points),
                                   actual, points, where);
  }
}

// An OctoMap-like map (engine/synthetic_world.h: rooms, walls with doors, furniture, unobserved regions) written
// and read back through the OctoMap I/O, so that the world is what a real map loads to: bounds from the tree's
// extent, not a multiple of the 8³ bricks, unknown wherever the tree has no leaf.
TEST_P(Conformance, PointVisibilityEqualsTheReferenceOnAnOctomapLikeMap) {
  TestFolder folder;
  save_octomap(make_synthetic_map({.size_x = 9.3, .size_y = 6.7, .size_z = 2.7, .resolution = 0.1, .seed = 11}),
               folder.file("map.bt"));
  const World world = load_octomap(folder.file("map.bt"));
  const Eigen::Vector3i dims = world.dims();
  ASSERT_TRUE(dims.x() % kBrickEdge != 0 || dims.y() % kBrickEdge != 0 || dims.z() % kBrickEdge != 0)
      << dims.transpose();
  std::mt19937_64 rng(5);
  std::vector<Pose> poses = random_free_poses(world, 12, rng);
  for (const Pose& pose : poses_that_cannot_see(world)) poses.insert(poses.begin() + 2, pose);
  const std::vector<Eigen::Vector3d> points = random_points(world, 4000, 0.2, rng);
  const Camera camera = point_visibility_camera();
  const auto actual = evaluator(world)->point_visibility(camera, poses, points);
  expect_point_visibility_by_definition(world, camera, poses, points, actual, 150, "map");
  expect_both_outcomes_common(actual, "map");
  if (GetParam() != "reference")
    expect_same_point_visibility(make_evaluator("reference", world, {.threads = 2})->point_visibility(camera, poses,
                                                                                                    points),
                                 actual, points, "map");
}

TEST_P(Conformance, PointVisibilityPicksUpWorldChangesBetweenCalls) {
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  const Camera camera = centred_camera(64, 48, 40.0);
  const std::vector<Pose> poses{looking_along_x({0.52, 1.52, 1.55})};
  // Voxel (20, 15, 15), centre (2.05, 1.55, 1.55): through x in [1.5, 1.6) the segment has y in [1.539, 1.541],
  // z = 1.55, so it crosses voxel (15, 15, 15) and not (15, 18, 15).
  const std::vector<Eigen::Vector3d> points{{2.04, 1.51, 1.56}};
  auto backend = evaluator(world);
  auto hidden = [&] {
    const auto result = backend->point_visibility(camera, poses, points);
    EXPECT_EQ(result.at(0).in_view.at(0), 1);
    return result.at(0).hidden.at(0);
  };
  EXPECT_EQ(hidden(), 0);
  world.fill({15, 15, 15}, {16, 16, 16}, Cell::occupied());
  EXPECT_EQ(hidden(), 1);
  // Moved off the segment, after an evaluate() that syncs too: not hidden again.
  world.fill({15, 15, 15}, {16, 16, 16}, Cell::free());
  world.fill({15, 18, 15}, {16, 19, 16}, Cell::landmark(4));
  EXPECT_EQ(backend->evaluate(camera, poses)[0].status, PoseStatus::ok);
  EXPECT_EQ(hidden(), 0);
  // A whole uniform brick turned solid (voxels 16..23 along x) hides it too.
  world.fill({16, 8, 8}, {24, 24, 24}, Cell::unknown());
  EXPECT_EQ(hidden(), 0);  // unknown is not solid
  world.fill({16, 8, 8}, {24, 24, 24}, Cell::occupied());
  EXPECT_EQ(hidden(), 1);
}

// The registry, without building a backend: the names as documented (README, `vantage info`), and options
// refused before any backend is made, each naming the field, the value and the rule.
TEST(Registry, NamesEveryBackendAndRefusesUnknownNamesAndBadOptions) {
  const std::vector<std::string> documented = {"embree", "egl", "egl-compute", "reference"};
  EXPECT_EQ(backend_names(), documented);
  const World world({0, 0, 0}, 1.0, {1, 1, 1});
  const auto refusal = [&](std::string_view name, const BackendOptions& options) -> InputError {
    try {
      make_evaluator(name, world, options);
    } catch (const InputError& error) {
      return error;
    }
    ADD_FAILURE() << name << ": no InputError";
    return InputError("", 0, "", "", "");
  };
  const InputError unknown = refusal("vulkan", {});
  EXPECT_EQ(unknown.field(), "backend");
  EXPECT_EQ(unknown.value(), "vulkan");
  for (const std::string& name : documented) {
    EXPECT_NE(unknown.expected().find(name), std::string::npos) << unknown.what();
    const InputError threads = refusal(name, {.threads = -1});
    EXPECT_EQ(threads.field(), "threads") << name;
    EXPECT_EQ(threads.value(), "-1") << name;
    EXPECT_NE(threads.expected().find("0"), std::string::npos) << threads.what();
    const InputError device = refusal(name, {.egl_device = -2});
    EXPECT_EQ(device.field(), "egl_device") << name;
    EXPECT_EQ(device.value(), "-2") << name;
    EXPECT_NE(device.expected().find(">= 0"), std::string::npos) << device.what();
  }
}

// GoogleTest names allow only letters, digits and '_': "egl-compute" runs as Backends/Conformance.*/egl_compute.
// ----------------------------------------------------------------------------------------------------------
// Distorted cameras: the backends that trace each pixel's own ray (reference, embree, egl-compute) honour the lens;
// the raster one (egl) projects and rasterises as a pinhole does and refuses it. Expected values from OpenCV's lens
// model.

bool traces_distorted_cameras(const std::string& backend) { return backend != "egl"; }

const std::vector<double> kBarrel = {-0.3, 0.1, 0.002, -0.001, 0.0};

Camera barrel_camera() {
  Camera camera = centred_camera(64, 48, 40.0);
  camera.cx += 1.3;
  camera.cy -= 0.7;
  camera.distortion = Distortion(DistortionModel::plumb_bob, {kBarrel[0], kBarrel[1], kBarrel[2], kBarrel[3], kBarrel[4]});
  camera.validate("barrel");
  return camera;
}

cv::Matx33d camera_matrix(const Camera& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

void expect_distortion_refused(const std::function<void()>& call) {
  try {
    call();
    ADD_FAILURE() << "a pinhole-only backend accepted a distorted camera";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "distortion_model");
    EXPECT_EQ(error.value(), "plumb_bob");
  }
}

TEST_P(Conformance, DistortedCameraSeesALandmarkOnAWallThroughThePixelRaysOpenCvGives) {
  // The lens widens the view to some 60° off axis at the corners: the wall is wide enough to fill it.
  World world({0, 0, 0}, 0.1, {40, 80, 80});
  fill_metres(world, {3.0, 0, 0}, {3.1, 8, 8}, Cell::occupied());
  const double y0 = 2.6, y1 = 4.3, z0 = 2.9, z1 = 4.6;  // the landmark patch on the wall's face, out to the wide edges
  fill_metres(world, {3.0, y0, z0}, {3.1, y1, z1}, Cell::landmark(7));
  const Camera camera = barrel_camera();
  const Eigen::Vector3d eye(1.05, 4.03, 4.04);
  const Pose pose = looking_along_x(eye);
  if (!traces_distorted_cameras(GetParam())) {
    expect_distortion_refused([&] { evaluate_one(world, camera, pose); });
    expect_distortion_refused([&] { evaluator(world)->render(camera, pose); });
    return;
  }
  // Each pixel centre's ray from OpenCV meets the wall's face x = 3.0 at depth 1.95; image x runs along −y and
  // image y along −z. Pixels whose hit is within 1e-5 m of the patch's edges are left out (float rays).
  std::vector<cv::Point2d> pixels, rays;
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) pixels.emplace_back(i, j);
  cv::undistortPoints(pixels, rays, camera_matrix(camera), kBarrel, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-16));
  const LabelImage image = evaluator(world)->render(camera, pose);
  std::uint64_t expected_landmark = 0, unsure = 0, pinhole_would_differ = 0;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const double y = eye.y() - 1.95 * rays[k].x, z = eye.z() - 1.95 * rays[k].y;
    const double margin = std::min({std::abs(y - y0), std::abs(y - y1), std::abs(z - z0), std::abs(z - z1)});
    const bool on_patch = y >= y0 && y < y1 && z >= z0 && z < z1;
    const double y_pinhole = eye.y() - 1.95 * (pixels[k].x - camera.cx) / camera.fx;
    const double z_pinhole = eye.z() - 1.95 * (pixels[k].y - camera.cy) / camera.fy;
    pinhole_would_differ += on_patch != (y_pinhole >= y0 && y_pinhole < y1 && z_pinhole >= z0 && z_pinhole < z1);
    if (margin < 1e-5) {
      ++unsure;
      continue;
    }
    expected_landmark += on_patch;
    EXPECT_EQ(image.classes[k], on_patch ? PixelClass::landmark : PixelClass::occupied) << pixels[k];
    EXPECT_EQ(image.landmark_ids[k], on_patch ? 7 : 0) << pixels[k];
    EXPECT_NEAR(image.depths[k], 1.95, 1e-5) << pixels[k];
    EXPECT_NEAR(image.ranges[k], 1.95 * std::hypot(rays[k].x, rays[k].y, 1.0), 1e-5) << pixels[k];
  }
  ASSERT_EQ(unsure, 0u);
  EXPECT_GT(pinhole_would_differ, 50u) << "the lens must matter in this view";
  const ViewCounts counts = evaluate_one(world, camera, pose);
  EXPECT_EQ(counts.landmark_px, expected_landmark);
  EXPECT_EQ(counts.occupied_px, std::uint64_t(camera.pixel_count()) - expected_landmark);
}

TEST_P(Conformance, DistortedCameraCountsTheUnknownVoxelsWhoseCentresCvProjectPointsPutsInTheImage) {
  // An unknown slab wider than the view, so that the bulging border decides which voxels are in it.
  World world({0, 0, 0}, 0.1, {30, 30, 30});
  fill_metres(world, {1.5, 0.0, 0.0}, {2.5, 3.0, 3.0}, Cell::unknown());
  const Camera camera = barrel_camera();
  const Eigen::Vector3d eye(0.52, 1.52, 1.55);
  const Pose pose = looking_along_x(eye);
  const EvaluateOptions options{.occlusion = false};
  if (!traces_distorted_cameras(GetParam())) {
    expect_distortion_refused([&] { evaluate_one(world, camera, pose, options); });
    return;
  }
  std::vector<cv::Point3d> centres;
  for (int x = 15; x < 25; ++x)
    for (int y = 0; y < 30; ++y)
      for (int z = 0; z < 30; ++z) {
        const Eigen::Vector3d p = pose.inverse() * world.centre({x, y, z});
        centres.emplace_back(p.x(), p.y(), p.z());
      }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(centres, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(camera), kBarrel, projected);
  std::uint64_t in_view = 0, in_pinhole_view = 0;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    in_view += projected[k].x >= -0.5 && projected[k].x < camera.width - 0.5 && projected[k].y >= -0.5 &&
               projected[k].y < camera.height - 0.5;
    const double u = camera.fx * centres[k].x / centres[k].z + camera.cx;
    const double v = camera.fy * centres[k].y / centres[k].z + camera.cy;
    in_pinhole_view += u >= -0.5 && u < camera.width - 0.5 && v >= -0.5 && v < camera.height - 0.5;
  }
  // This lens grows all the way (1 - 0.9 r² + 0.5 r⁴ > 0), so OpenCV's formula is the whole story here.
  ASSERT_TRUE(std::isinf(camera.distortion.valid_radius()));
  EXPECT_GT(in_view, in_pinhole_view + 100) << "barrel distortion widens the view";
  EXPECT_EQ(evaluate_one(world, camera, pose, options).unknown_voxels, in_view);
}

TEST_P(Conformance, ALensWithZeroCoefficientsRendersThePinholesImage) {
  std::mt19937_64 rng(20261224);
  const World world = random_room(rng);
  const auto poses = random_free_poses(world, 4, rng);
  const Camera pinhole = centred_camera(61, 47, 45.0);  // sides that are no multiple of a ray-packet tile
  Camera lens = pinhole;
  lens.distortion = Distortion(DistortionModel::plumb_bob, {0, 0, 0, 0, 0});
  ASSERT_TRUE(lens.distorted());
  auto backend = evaluator(world);
  if (!traces_distorted_cameras(GetParam())) {
    // A lens given in code is a lens, even one that bends nothing: the pinhole-only backends refuse it too.
    expect_distortion_refused([&] { backend->render(lens, poses.front()); });
    return;
  }
  // egl-compute computes a pinhole's rays in float in the shader and reads a lens's from the host's double ones
  // rounded to float: a ray that grazes an edge may land on its other side (the 0.1 % of
  // AgreesWithTheReferenceOnRandomWorlds). The CPU ray casters compute both the same way: exactly equal.
  const bool float_rays = GetParam() == "egl-compute";
  std::uint64_t pixels = 0, differ = 0;
  for (const Pose& pose : poses) {
    const LabelImage a = backend->render(pinhole, pose), b = backend->render(lens, pose);
    for (std::size_t k = 0; k < a.classes.size(); ++k) {
      ++pixels;
      const bool same = a.classes[k] == b.classes[k] && a.landmark_ids[k] == b.landmark_ids[k] &&
                        (a.depths[k] == b.depths[k] || (float_rays && std::abs(a.depths[k] - b.depths[k]) < 1e-4f));
      differ += !same;
    }
  }
  if (float_rays)
    EXPECT_LE(double(differ), 0.001 * double(pixels)) << differ << " of " << pixels;
  else
    EXPECT_EQ(differ, 0u);
  const auto a = backend->evaluate(pinhole, poses), b = backend->evaluate(lens, poses);
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const auto close = [&](std::uint64_t x, std::uint64_t y) {
      return float_rays ? double(std::max(x, y) - std::min(x, y)) <= std::max(1.0, 0.001 * double(x)) : x == y;
    };
    EXPECT_TRUE(close(a[p].occupied_px, b[p].occupied_px)) << p;
    EXPECT_TRUE(close(a[p].landmark_px, b[p].landmark_px)) << p;
    EXPECT_EQ(a[p].unknown_voxels, b[p].unknown_voxels);  // the volumetric rule is exact everywhere
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::ValuesIn(backend_names()), backend_test_name);

}  // namespace
}  // namespace vantage
