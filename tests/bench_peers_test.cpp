// The benchmark's OctoMap peer and its generated map. The peer's per-view counts (one castRay per pixel, rows in
// parallel) are checked against Vantage's reference traversal on a small map written through liboctomap — a
// second, independent implementation — and the generated map against its specification.
#include "bench/peers/octomap_peer.h"

#include "engine/error.h"
#include "engine/octomap_io.h"
#include "engine/pose_sampling.h"
#include "engine/synthetic_world.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace vantage {
namespace {

TEST(BenchPeers, CastRayCountsMatchReferenceOnSmallMap) {
  // 4 × 3 × 2.5 m at 10 cm: a closed room (walls, floor, ceiling), a box, and an unobserved block.
  World world(Eigen::Vector3d::Zero(), 0.1, {40, 30, 25}, Cell::free());
  world.fill({0, 0, 0}, {40, 30, 1}, Cell::occupied());
  world.fill({0, 0, 24}, {40, 30, 25}, Cell::occupied());
  world.fill({0, 0, 0}, {1, 30, 25}, Cell::occupied());
  world.fill({39, 0, 0}, {40, 30, 25}, Cell::occupied());
  world.fill({0, 0, 0}, {40, 1, 25}, Cell::occupied());
  world.fill({0, 29, 0}, {40, 30, 25}, Cell::occupied());
  world.fill({10, 10, 1}, {16, 15, 9}, Cell::occupied());
  world.fill({25, 5, 1}, {35, 12, 20}, Cell::unknown());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vantage_peer_test_" + std::to_string(::getpid()) + ".bt")).string();
  save_octomap(world, path);
  const octomap::OcTree tree(path);
  std::filesystem::remove(path);

  Camera camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = camera.fy = 56.0;
  camera.cx = 31.5;
  camera.cy = 23.5;
  camera.near = 0.01;
  PoseSampling sampling;
  sampling.margin = 0.3;
  const auto poses = sample_free_poses(world, 8, 3, sampling);
  auto reference = make_evaluator("reference", world, {.threads = 1});
  const auto expected = reference->evaluate(camera, poses, {.volumetric = false});
  std::uint64_t pixels = 0, disputed = 0, unknown = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const ViewCounts serial = peers::castray_counts(tree, world, camera, poses[k], 1);
    const ViewCounts parallel = peers::castray_counts(tree, world, camera, poses[k], 2);
    EXPECT_EQ(serial.occupied_px, parallel.occupied_px);
    EXPECT_EQ(serial.unknown_px, parallel.unknown_px);
    EXPECT_EQ(serial.occupied_px + serial.unknown_px + serial.background_px, std::uint64_t(camera.pixel_count()));
    const ViewCounts want = peers::as_castray_classes(expected[k]);
    EXPECT_EQ(serial.background_px, 0u) << "a closed room has no background";
    disputed += std::uint64_t(std::llabs(std::int64_t(serial.occupied_px) - std::int64_t(want.occupied_px)));
    unknown += want.unknown_px;
    pixels += std::uint64_t(camera.pixel_count());
  }
  ASSERT_GT(unknown, 0u) << "the poses must see the unobserved block";
  // castRay steps in float from the optical centre: a pixel whose ray grazes a voxel edge may differ.
  EXPECT_LE(double(disputed) / double(pixels), 1e-3) << disputed << " of " << pixels;
}

TEST(BenchPeers, SyntheticMapFollowsItsSpec) {
  SyntheticMapSpec spec;  // 40 × 30 × 3 m at 5 cm
  const World a = make_synthetic_map(spec);
  EXPECT_EQ(a.dims(), Eigen::Vector3i(800, 600, 60));
  const World b = make_synthetic_map(spec);
  spec.seed = 2;
  const World c = make_synthetic_map(spec);
  std::int64_t counts[4] = {0, 0, 0, 0}, differences_ab = 0, differences_ac = 0;
  for (int z = 0; z < 60; z += 3)
    for (int y = 0; y < 600; y += 3)
      for (int x = 0; x < 800; x += 3) {
        const Eigen::Vector3i v(x, y, z);
        ++counts[int(a.at(v).label)];
        differences_ab += !(a.at(v) == b.at(v));
        differences_ac += !(a.at(v) == c.at(v));
      }
  EXPECT_EQ(differences_ab, 0) << "same seed, same map";
  EXPECT_GT(differences_ac, 0) << "another seed, another map";
  EXPECT_GT(counts[int(Label::free)], counts[int(Label::occupied)]);
  EXPECT_GT(counts[int(Label::unknown)], 0);
  EXPECT_GT(counts[int(Label::occupied)], 0);
  // The floor layer is occupied everywhere.
  for (int x = 0; x < 800; x += 37) EXPECT_EQ(a.at({x, 300, 0}).label, Label::occupied);
  EXPECT_THROW(make_synthetic_map({.resolution = 0.0}), InputError);
}

}  // namespace
}  // namespace vantage
