// What is specific to the egl-compute path (the shared cases are in backend_conformance_test.cpp): batches split
// over several dispatches, uniform-brick skipping at brick edges, the dense-brick pool growing and reusing slots
// as the world changes, worlds with more landmark ids than the shared-memory histogram holds, and the GPU
// visibility test of the volumetric counts. Expected values come from the reference traversal (centre_visible, the
// reference backend) or from the same poses scored one at a time; skipped without an EGL context.
#include "engine/backends/egl_compute_visibility.h"
#include "engine/evaluator.h"
#include "engine/pose_sampling.h"
#include "engine/view_counting.h"
#include "engine/segment_visibility.h"

#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <random>

namespace vantage {
namespace {

Camera test_camera(int width = 48, int height = 36) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 0.8 * width;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  camera.near = 0.02;
  camera.far = 50.0;
  return camera;
}

std::unique_ptr<Evaluator> compute_or_null(const World& world, std::string& why) {
  return evaluator_or_null("egl-compute", world, {.threads = 2}, why);
}


// Fraction of pixels whose class and landmark id agree with the reference, over all poses.
double agreement_with_reference(const World& world, Evaluator& backend, const Camera& camera,
                                const std::vector<Pose>& poses) {
  auto reference = make_evaluator("reference", world, {.threads = 2});
  std::uint64_t same = 0, pixels = 0;
  for (const Pose& pose : poses) {
    const LabelImage a = reference->render(camera, pose), b = backend.render(camera, pose);
    for (std::size_t k = 0; k < a.classes.size(); ++k)
      same += a.classes[k] == b.classes[k] && a.landmark_ids[k] == b.landmark_ids[k];
    pixels += a.classes.size();
  }
  return double(same) / double(pixels);
}

World blocky_world(std::mt19937_64& rng) {
  // Brick-aligned boxes (whole uniform bricks of every label) mixed with unaligned ones (dense bricks).
  World world({0.3, -0.2, 0.0}, 0.05, {64, 56, 40});
  std::uniform_int_distribution<int> brick_x(0, 7), brick_y(0, 6), brick_z(0, 4), kind(0, 3), voxel(0, 55),
      size(1, 9);
  for (int b = 0; b < 12; ++b) {
    const Eigen::Vector3i lo = Eigen::Vector3i(brick_x(rng), brick_y(rng), brick_z(rng)) * 8;
    const int k = kind(rng);
    const Cell cell = k == 0 ? Cell::occupied() : k == 1 ? Cell::unknown() : Cell::landmark(std::uint16_t(100 + b));
    world.fill(lo, lo + Eigen::Vector3i::Constant(8), cell);
  }
  for (int b = 0; b < 20; ++b) {
    const Eigen::Vector3i lo(voxel(rng), voxel(rng), voxel(rng) % 40);
    world.fill(lo, lo + Eigen::Vector3i(size(rng), size(rng), size(rng)),
               b % 3 == 0 ? Cell::unknown() : Cell::landmark(std::uint16_t(1 + b)));
  }
  return world;
}

TEST(EglCompute, BatchOverSeveralDispatchesEqualsOnePoseAtATime) {
  std::mt19937_64 rng(7);
  const World world = blocky_world(rng);
  const auto poses = random_free_poses(world, 11, rng);
  std::string why;
  // 11 views = 4 dispatches of at most 3.
  auto split = evaluator_or_null("egl-compute", world, {.threads = 2, .compute_max_views = 3}, why);
  if (!split) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto single = make_evaluator("egl-compute", world, {.threads = 2});
  const Camera camera = test_camera();
  const EvaluateOptions options{.landmark_min_px = 5, .volumetric = false};
  const auto batched = split->evaluate(camera, poses, options);
  ASSERT_EQ(batched.size(), poses.size());
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const ViewCounts one = single->evaluate(camera, std::span<const Pose>(&poses[p], 1), options).at(0);
    EXPECT_EQ(batched[p].unknown_px, one.unknown_px) << p;
    EXPECT_EQ(batched[p].occupied_px, one.occupied_px) << p;
    EXPECT_EQ(batched[p].landmark_px, one.landmark_px) << p;
    EXPECT_EQ(batched[p].background_px, one.background_px) << p;
    EXPECT_EQ(batched[p].landmark_px_by_id, one.landmark_px_by_id) << p;
    EXPECT_EQ(batched[p].distinct_landmarks, one.distinct_landmarks) << p;
    EXPECT_EQ(batched[p].unknown_px + batched[p].occupied_px + batched[p].landmark_px + batched[p].background_px +
                  batched[p].out_of_range_px,
              std::uint64_t(camera.pixel_count()));
  }
}

TEST(EglCompute, UniformBrickSkippingAgreesWithTheReferenceAtBrickEdges) {
  std::mt19937_64 rng(11);
  const World world = blocky_world(rng);
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto poses = random_free_poses(world, 10, rng);
  // Eyes on brick corners looking along the grid axes: rays run inside brick faces, where the skip must settle
  // the order of equal crossings exactly as the voxel walk does.
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.3 + 0.4, -0.2 + 0.8, 0.4), Eigen::Vector3d(2.3, 1.0, 0.8)}) {
    for (double pan : {0.0, 1.5707963267948966, 0.7853981633974483})
      if (classify_pose(world, pose_from_pan_tilt(eye, pan, 0.0)) == PoseStatus::ok)
        poses.push_back(pose_from_pan_tilt(eye, pan, 0.0));
  }
  EXPECT_GE(agreement_with_reference(world, *backend, test_camera(64, 48), poses), 0.999);
}

TEST(EglCompute, DensePoolGrowsAndReusesSlotsAsTheWorldChanges) {
  World world({0, 0, 0}, 0.1, {80, 40, 40});
  world.fill({30, 0, 0}, {31, 40, 40}, Cell::occupied());  // one unaligned wall: a column of dense bricks
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  const Camera camera = test_camera();
  std::mt19937_64 rng(5);
  const std::vector<Pose> poses{pose_from_pan_tilt({1.05, 2.02, 2.03}, 0.0, 0.0),
                                pose_from_pan_tilt({1.05, 2.02, 2.03}, 0.3, 0.2)};
  EXPECT_GE(agreement_with_reference(world, *backend, camera, poses), 0.999);
  // Many more dense bricks than the pool first held (it grows, keeping the wall's bricks), with new ids.
  std::uniform_int_distribution<int> x(35, 78), yz(1, 38);
  for (int b = 0; b < 300; ++b)
    world.set({x(rng), yz(rng), yz(rng)}, b % 2 ? Cell::unknown() : Cell::landmark(std::uint16_t(500 + b)));
  EXPECT_GE(agreement_with_reference(world, *backend, camera, poses), 0.999);
  // The wall goes (its bricks turn uniform, freeing their slots), then comes back elsewhere (reusing them).
  world.fill({30, 0, 0}, {31, 40, 40}, Cell::free());
  world.fill({20, 0, 0}, {21, 40, 40}, Cell::landmark(9));
  EXPECT_GE(agreement_with_reference(world, *backend, camera, poses), 0.999);
  const auto counts = backend->evaluate(camera, std::span<const Pose>(&poses[0], 1), {.volumetric = false}).at(0);
  EXPECT_EQ(counts.landmark_px, std::uint64_t(camera.pixel_count()));  // the new wall fills the view
  ASSERT_EQ(counts.landmark_px_by_id.size(), 1u);
  EXPECT_EQ(counts.landmark_px_by_id[0].first, 9);
}

TEST(EglCompute, MoreLandmarkIdsThanTheSharedHistogramHoldsAreCountedPerId) {
  // 6000 distinct ids (beyond the 4096 shared-memory bins, so counted with global atomics), one per voxel of a
  // wall facing the camera.
  World world({0, 0, 0}, 0.1, {30, 100, 80});
  for (int y = 10; y < 90; ++y)
    for (int z = 2; z < 77; ++z) world.set({20, y, z}, Cell::landmark(std::uint16_t(1 + (y - 10) * 75 + (z - 2))));
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto reference = make_evaluator("reference", world, {.threads = 2});
  Camera camera = test_camera(96, 72);
  camera.fx = camera.fy = 20.0;  // wide enough to see the whole wall, about one pixel per id
  const Pose pose = pose_from_pan_tilt({0.05, 5.01, 3.98}, 0.0, 0.0);
  const EvaluateOptions options{.landmark_min_px = 2, .volumetric = false};
  const ViewCounts expected = reference->evaluate(camera, std::span<const Pose>(&pose, 1), options).at(0);
  const ViewCounts actual = backend->evaluate(camera, std::span<const Pose>(&pose, 1), options).at(0);
  ASSERT_GT(expected.landmark_px_by_id.size(), 4096u);
  // Pixels whose id differs: only rays through voxel edges may (float against double), so a handful at most.
  std::map<std::uint16_t, std::int64_t> difference;
  for (const auto& [id, px] : expected.landmark_px_by_id) difference[id] += std::int64_t(px);
  for (const auto& [id, px] : actual.landmark_px_by_id) difference[id] -= std::int64_t(px);
  std::int64_t moved = 0;
  for (const auto& entry : difference) moved += std::abs(entry.second);
  EXPECT_LE(moved, 4);
  EXPECT_EQ(actual.landmark_px, expected.landmark_px);
  EXPECT_TRUE(std::is_sorted(actual.landmark_px_by_id.begin(), actual.landmark_px_by_id.end()));
  EXPECT_NEAR(double(actual.distinct_landmarks), double(expected.distinct_landmarks), 4.0);
}

// blocky_world with scattered solid voxels, so that segments are hidden inside dense bricks as well as by whole
// uniform bricks.
World cluttered_world(std::mt19937_64& rng) {
  World world = blocky_world(rng);
  std::uniform_int_distribution<int> x(0, 63), y(0, 55), z(0, 39);
  for (int k = 0; k < 1500; ++k) world.set({x(rng), y(rng), z(rng)}, k % 4 ? Cell::occupied() : Cell::landmark(7));
  return world;
}

TEST(EglCompute, GpuVisibilityFlagsAgreeWithCentreVisibleOnRandomCandidates) {
  std::mt19937_64 rng(23);
  const World world = cluttered_world(rng);
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  std::uniform_int_distribution<int> x(0, 63), y(0, 55), z(0, 39);
  std::size_t same = 0, total = 0, visible_count = 0;
  std::vector<Eigen::Vector3d> eyes;
  for (const Pose& pose : random_free_poses(world, 12, rng)) eyes.push_back(pose.translation());
  // Eyes on voxel corners and edges too, where segments to centres pass exactly through edges and corners of
  // other voxels (eye and centre both on the half-voxel lattice): the ties the exact walk settles.
  for (std::size_t e = 0, random_eyes = eyes.size(); e < random_eyes; ++e) {
    const Eigen::Vector3d corner = world.origin() + ((eyes[e] - world.origin()) / world.resolution()).array().round().matrix() * world.resolution();
    if (const auto voxel = world.voxel_at(corner); voxel && world.at(*voxel).label == Label::free) eyes.push_back(corner);
  }
  ASSERT_GT(eyes.size(), 14u);
  for (const Eigen::Vector3d& eye : eyes) {
    // Candidates anywhere in the world, of any label (weighted candidates may be solid), 10 000 per eye: several
    // dispatches of 4096.
    std::vector<VolumetricCandidate> candidates;
    for (int k = 0; k < 10000; ++k) {
      const Eigen::Vector3i voxel(x(rng), y(rng), z(rng));
      const Eigen::Vector3d centre = world.centre(voxel);
      candidates.push_back({voxel, centre, (centre - eye).norm(), world.at(voxel).label == Label::unknown, 1.0f});
    }
    const std::vector<std::uint8_t> gpu = gpu_centre_visibility(*backend, eye, candidates);
    ASSERT_EQ(gpu.size(), candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const bool expected = centre_visible(world, eye_on_lattice(world, eye), candidates[c].voxel);
      same += (gpu[c] != 0) == expected;
      visible_count += expected;
      ++total;
    }
  }
  // Not a degenerate sample: both outcomes are common.
  EXPECT_GT(visible_count, total / 20);
  EXPECT_LT(visible_count, total - total / 20);
  EXPECT_EQ(same, total) << total - same << " of " << total << " differ";
}

TEST(EglCompute, VolumetricCountsMatchTheReferenceOverDenseAndUniformBricks) {
  std::mt19937_64 rng(29);
  World world = cluttered_world(rng);
  // Unknown space behind, in uniform bricks (x from 48) and in the dense bricks of its unaligned face (x 45..47).
  world.fill({45, 0, 0}, {64, 56, 40}, Cell::unknown());
  // A weight layer over part of the world (solid, free and unknown voxels alike), so that weighted_sum sums more
  // than the unknown voxels.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int z = 0; z < 40; z += 2)
    for (int y = 0; y < 56; ++y)
      for (int x = 0; x < 32; ++x) world.set_weight({x, y, z}, float(unit(rng)));
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  auto reference = make_evaluator("reference", world, {.threads = 2});
  Camera camera = test_camera(64, 48);
  camera.min_range = 0.05;
  camera.max_range = 2.5;
  const auto poses = random_free_poses(world, 16, rng);
  const EvaluateOptions options{.volumetric = true, .range_weighting = RangeWeighting::gaussian};
  const auto expected = reference->evaluate(camera, poses, options);
  const auto actual = backend->evaluate(camera, poses, options);
  ASSERT_EQ(actual.size(), poses.size());
  std::uint64_t unknown_total = 0;
  double weighted_total = 0.0;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    ASSERT_EQ(actual[p].status, PoseStatus::ok);
    // The same walk in integers: the same voxels, so the same counts, and sums that differ only in the order of
    // their terms.
    EXPECT_EQ(actual[p].unknown_voxels, expected[p].unknown_voxels) << p;
    EXPECT_NEAR(actual[p].weighted_sum, expected[p].weighted_sum, 1e-9 * std::max(1.0, expected[p].weighted_sum))
        << p;
    unknown_total += expected[p].unknown_voxels;
    weighted_total += expected[p].weighted_sum;
  }
  EXPECT_GT(unknown_total, 1000u);  // the views do see unknown space
  EXPECT_GT(weighted_total, 100.0);
  // The same poses once more, after a change that turns a dense brick uniform solid: the GPU copy follows.
  world.fill({0, 0, 0}, {64, 56, 8}, Cell::occupied());
  const auto expected_after = reference->evaluate(camera, poses, options);
  const auto actual_after = backend->evaluate(camera, poses, options);
  for (std::size_t p = 0; p < poses.size(); ++p) {
    EXPECT_EQ(actual_after[p].status, expected_after[p].status) << p;
    EXPECT_EQ(actual_after[p].unknown_voxels, expected_after[p].unknown_voxels) << p;
  }
}

TEST(EglCompute, DescriptionNamesTheRendererAndTheGrid) {
  const World world({0, 0, 0}, 0.1, {20, 20, 20});
  std::string why;
  auto backend = compute_or_null(world, why);
  if (!backend) VANTAGE_SKIP_UNAVAILABLE() << why;
  const std::string description = backend->description();
  EXPECT_NE(description.find("GL "), std::string::npos) << description;
  EXPECT_NE(description.find("3x3x3 bricks"), std::string::npos) << description;
}

}  // namespace
}  // namespace vantage
