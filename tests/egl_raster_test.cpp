// What only the egl raster path has: batches split over several atlases, incremental re-upload of changed chunks,
// an asymmetric camera matrix through the projection built for GL, and shader errors that name the shader. The
// semantics every backend shares are in backend_conformance_test.cpp. Needs an EGL context; skipped without one.
#include "engine/backends/egl_context.h"
#include "engine/backends/gl_objects.h"
#include "engine/evaluator.h"
#include "engine/pose_sampling.h"
#include "engine/view_counting.h"

#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

namespace vantage {
namespace {

std::unique_ptr<Evaluator> try_egl(const World& world, std::string& why) {
  return evaluator_or_null("egl", world, {.threads = 2}, why);
}

World furnished_world() {
  World world({-0.5, 0.25, 0.0}, 0.1, {40, 30, 20});
  world.fill({0, 0, 0}, {40, 30, 1}, Cell::occupied());  // floor
  world.fill({30, 0, 0}, {31, 30, 20}, Cell::unknown());  // a wall of unknown
  world.fill({10, 5, 1}, {14, 9, 6}, Cell::landmark(11));
  world.fill({18, 18, 1}, {22, 21, 4}, Cell::landmark(4));
  world.fill({5, 20, 1}, {9, 26, 12}, Cell::occupied());
  return world;
}

std::vector<Pose> free_poses(const World& world, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return random_free_poses(world, count, rng);
}

Camera tiny_camera() {
  Camera camera;
  camera.width = 16;
  camera.height = 12;
  camera.fx = camera.fy = 12.0;
  camera.cx = 7.5;
  camera.cy = 5.5;
  camera.near = 0.02;
  camera.max_range = 2.0;
  return camera;
}

void expect_same_pixels(const ViewCounts& a, const ViewCounts& b, std::size_t p) {
  EXPECT_EQ(a.status, b.status) << p;
  EXPECT_EQ(a.unknown_px, b.unknown_px) << p;
  EXPECT_EQ(a.occupied_px, b.occupied_px) << p;
  EXPECT_EQ(a.landmark_px, b.landmark_px) << p;
  EXPECT_EQ(a.background_px, b.background_px) << p;
  EXPECT_EQ(a.out_of_range_px, b.out_of_range_px) << p;
  EXPECT_EQ(a.landmark_px_by_id, b.landmark_px_by_id) << p;
  EXPECT_EQ(a.distinct_landmarks, b.distinct_landmarks) << p;
}

TEST(EglRaster, ABatchOfSeveralAtlasesCountsLikeOnePoseAtATime) {
  const World world = furnished_world();
  std::string why;
  auto backend = try_egl(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  // More poses than one atlas holds (at most 256 views), with poses that cannot see mixed in.
  std::vector<Pose> poses = free_poses(world, 600, 7);
  Pose outside = poses[0];
  outside.translation() = Eigen::Vector3d(50, 50, 50);
  poses.insert(poses.begin() + 255, outside);
  poses.insert(poses.begin() + 3, outside);
  const Camera camera = tiny_camera();
  const EvaluateOptions options{.landmark_min_px = 3, .volumetric = false};
  const auto batch = backend->evaluate(camera, poses, options);
  ASSERT_EQ(batch.size(), poses.size());
  std::uint64_t landmark_views = 0;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const auto single = backend->evaluate(camera, std::span<const Pose>(&poses[p], 1), options);
    expect_same_pixels(batch[p], single.at(0), p);
    landmark_views += batch[p].landmark_px > 0;
    if (batch[p].status == PoseStatus::ok) {
      EXPECT_EQ(batch[p].unknown_px + batch[p].occupied_px + batch[p].landmark_px + batch[p].background_px +
                    batch[p].out_of_range_px,
                std::uint64_t(camera.pixel_count()));
    }
  }
  EXPECT_EQ(batch[3].status, PoseStatus::outside_world);
  EXPECT_GT(landmark_views, 10u);  // the per-id bins were exercised
}

TEST(EglRaster, AnEditedChunkIsReuploadedToMatchAFreshBuild) {
  World world = furnished_world();
  std::string why;
  auto backend = try_egl(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  const Camera camera = tiny_camera();
  const std::vector<Pose> poses = free_poses(world, 40, 11);
  backend->evaluate(camera, poses, {.volumetric = false});
  // Same ids (only chunk ranges re-uploaded), then a new id (dense table rebuilt), then a removal.
  world.fill({12, 12, 1}, {15, 14, 9}, Cell::occupied());
  world.fill({25, 3, 1}, {27, 6, 3}, Cell::landmark(11));
  for (int step = 0; step < 3; ++step) {
    if (step == 1) world.fill({2, 2, 1}, {4, 4, 3}, Cell::landmark(900));
    if (step == 2) world.fill({10, 5, 1}, {14, 9, 6}, Cell::free());
    std::vector<Pose> seeing;
    for (const Pose& pose : poses)
      if (classify_pose(world, pose) == PoseStatus::ok) seeing.push_back(pose);
    const auto incremental = backend->evaluate(camera, seeing, {.volumetric = false});
    auto fresh_backend = try_egl(world, why);
    const auto fresh = fresh_backend->evaluate(camera, seeing, {.volumetric = false});
    for (std::size_t p = 0; p < seeing.size(); ++p) expect_same_pixels(incremental[p], fresh[p], p);
  }
}

TEST(EglRaster, AnAsymmetricCameraMatrixSamplesTheReferenceRays) {
  const World world = furnished_world();
  std::string why;
  auto backend = try_egl(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto reference = make_evaluator("reference", world, {.threads = 2});
  Camera camera;
  camera.width = 53;
  camera.height = 31;
  camera.fx = 37.0;
  camera.fy = 52.0;
  camera.cx = 20.3;  // far off centre, so a half-pixel or row-order slip shows
  camera.cy = 11.7;
  camera.near = 0.05;
  std::uint64_t same = 0, pixels = 0, depth_ok = 0, hits = 0;
  for (const Pose& pose : free_poses(world, 20, 3)) {
    const LabelImage a = reference->render(camera, pose), b = backend->render(camera, pose);
    for (std::size_t k = 0; k < a.classes.size(); ++k) {
      const bool agree = a.classes[k] == b.classes[k] && a.landmark_ids[k] == b.landmark_ids[k];
      same += agree;
      if (agree && a.classes[k] != PixelClass::background) {
        ++hits;
        depth_ok += std::abs(a.depths[k] - b.depths[k]) <= 1e-4 * std::max(1.0f, a.depths[k]);
      }
    }
    pixels += a.classes.size();
  }
  EXPECT_GE(double(same) / double(pixels), 0.999) << same << " of " << pixels;
  ASSERT_GT(hits, pixels / 4);
  EXPECT_GE(double(depth_ok) / double(hits), 0.999) << depth_ok << " of " << hits;
}

TEST(EglRaster, DescriptionNamesTheRendererAndQuadCount) {
  const World world = furnished_world();
  std::string why;
  auto backend = try_egl(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  const Pose pose = free_poses(world, 1, 5)[0];
  backend->evaluate(tiny_camera(), std::span<const Pose>(&pose, 1));
  const EglContext context;
  EXPECT_NE(backend->description().find(context.renderer()), std::string::npos) << backend->description();
  EXPECT_NE(backend->description().find(" quads"), std::string::npos) << backend->description();
}

TEST(EglRaster, AShaderCompileErrorNamesTheShader) {
  std::unique_ptr<EglContext> context;
  try {
    context = std::make_unique<EglContext>();
  } catch (const BackendUnavailable& unavailable) {
    VANTAGE_SKIP_UNAVAILABLE() << unavailable.what();
  }
  context->make_current();
  // A valid shader broken only in this test, through a define.
  try {
    build_program({{GL_COMPUTE_SHADER, "raster_count.comp.glsl", "#error deliberately broken for a test"}});
    FAIL() << "a broken shader compiled";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("raster_count.comp.glsl"), std::string::npos) << error.what();
  }
}

// The GPU visibility test of the volumetric counts (GlSegmentVisibility over a GlVoxelGrid, as on egl-compute), on
// a world with uniform bricks of every label, dense bricks (unaligned boxes, scattered voxels) and a weight layer.
TEST(EglRaster, VolumetricCountsMatchTheReferenceOverDenseAndUniformBricks) {
  std::mt19937_64 rng(31);
  World world({0.3, -0.2, 0.0}, 0.05, {64, 56, 40});
  std::uniform_int_distribution<int> brick_x(0, 7), brick_y(0, 6), brick_z(0, 4), kind(0, 2), voxel(0, 55),
      size(1, 9), x(0, 63), y(0, 55), z(0, 39);
  for (int b = 0; b < 12; ++b) {  // brick-aligned boxes: uniform bricks
    const Eigen::Vector3i lo = Eigen::Vector3i(brick_x(rng), brick_y(rng), brick_z(rng)) * 8;
    const int k = kind(rng);
    const Cell cell = k == 0 ? Cell::occupied() : k == 1 ? Cell::unknown() : Cell::landmark(std::uint16_t(100 + b));
    world.fill(lo, lo + Eigen::Vector3i::Constant(8), cell);
  }
  for (int b = 0; b < 20; ++b) {  // unaligned boxes: dense bricks
    const Eigen::Vector3i lo(voxel(rng), voxel(rng), std::min(voxel(rng), 35));
    world.fill(lo, (lo + Eigen::Vector3i(size(rng), size(rng), size(rng))).cwiseMin(world.dims()),
               b % 3 ? Cell::occupied() : Cell::unknown());
  }
  for (int k = 0; k < 1500; ++k) world.set({x(rng), y(rng), z(rng)}, k % 4 ? Cell::occupied() : Cell::landmark(7));
  // Unknown space behind, in uniform bricks (x from 48) and in the dense bricks of its unaligned face (x 45..47).
  world.fill({45, 0, 0}, {64, 56, 40}, Cell::unknown());
  // A weight layer over part of the world (solid, free and unknown voxels alike), so that weighted_sum sums more
  // than the unknown voxels.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int wz = 0; wz < 40; wz += 2)
    for (int wy = 0; wy < 56; ++wy)
      for (int wx = 0; wx < 32; ++wx) world.set_weight({wx, wy, wz}, float(unit(rng)));
  std::string why;
  auto backend = try_egl(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto reference = make_evaluator("reference", world, {.threads = 2});
  Camera camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = camera.fy = 0.8 * camera.width;
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  camera.near = 0.02;
  camera.far = 50.0;
  camera.min_range = 0.05;
  camera.max_range = 2.5;
  const auto poses = free_poses(world, 16, 37);
  const EvaluateOptions options{.volumetric = true, .range_weighting = RangeWeighting::gaussian};
  auto check = [&](const char* when) {
    const auto expected = reference->evaluate(camera, poses, options);
    const auto actual = backend->evaluate(camera, poses, options);
    EXPECT_NE(backend->description().find("compute shader"), std::string::npos) << backend->description();
    EXPECT_EQ(actual.size(), poses.size());
    std::uint64_t unknown_total = 0;
    double weighted_total = 0.0;
    for (std::size_t p = 0; p < std::min(poses.size(), actual.size()); ++p) {
      EXPECT_EQ(actual[p].status, expected[p].status) << when << " " << p;
      // Ties at voxel edges may flip a voxel or two per view, never more.
      EXPECT_NEAR(double(actual[p].unknown_voxels), double(expected[p].unknown_voxels),
                  std::max(2.0, 1e-3 * double(expected[p].unknown_voxels)))
          << when << " " << p;
      EXPECT_NEAR(actual[p].weighted_sum, expected[p].weighted_sum, std::max(2.0, 1e-3 * expected[p].weighted_sum))
          << when << " " << p;
      unknown_total += expected[p].unknown_voxels;
      weighted_total += expected[p].weighted_sum;
    }
    return std::pair(unknown_total, weighted_total);
  };
  const auto [unknown_total, weighted_total] = check("before");
  EXPECT_GT(unknown_total, 1000u);  // the views do see unknown space
  EXPECT_GT(weighted_total, 100.0);
  // After a change that turns dense bricks uniform solid: the GPU grid follows (only the changed bricks).
  world.fill({0, 0, 0}, {64, 56, 8}, Cell::occupied());
  check("after");
}

}  // namespace
}  // namespace vantage
