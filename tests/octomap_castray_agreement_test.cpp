// Vantage's per-pixel labels on an OctoMap map against an independent per-pixel ray cast: liboctomap's own
// OcTree::castRay, the way volumetric information-gain planners score views today. A map is built and written
// with liboctomap, loaded through vantage::load_octomap, and every pixel of several views is cast both ways.
#include "engine/evaluator.h"
#include "engine/octomap_io.h"
#include "engine/pose_sampling.h"
#include "engine/view_counting.h"

#include "tests/backend_test_support.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <unistd.h>

namespace vantage {
namespace {

// A 6 × 4 × 2.5 m room at 10 cm: free inside, walls and floor occupied, random occupied boxes, and two regions
// never observed (unknown), one of them a slab across the ceiling.
std::string write_room_map() {
  const double res = 0.1;
  octomap::OcTree tree(res);
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> bx(3, 55), by(3, 35), bz(1, 18), size(1, 5);
  std::vector<std::array<int, 6>> boxes;
  for (int b = 0; b < 25; ++b) {
    const int x = bx(rng), y = by(rng), z = bz(rng);
    boxes.push_back({x, y, z, x + size(rng), y + size(rng), z + size(rng)});
  }
  auto in_box = [&](int x, int y, int z) {
    for (const auto& b : boxes)
      if (x >= b[0] && x < b[3] && y >= b[1] && y < b[4] && z >= b[2] && z < b[5]) return true;
    return false;
  };
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 40; ++y)
      for (int z = 0; z < 25; ++z) {
        if (z >= 22 && x >= 20) continue;                            // unknown slab under the ceiling
        if (x >= 45 && x < 52 && y >= 5 && y < 12 && z < 15) continue;  // an unknown block
        const bool wall = x == 0 || y == 0 || x == 59 || y == 39 || z == 0;
        const octomap::point3d centre(float((x + 0.5) * res), float((y + 0.5) * res), float((z + 0.5) * res));
        tree.updateNode(centre, wall || in_box(x, y, z));
      }
  tree.updateInnerOccupancy();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vantage_castray_room_" + std::to_string(::getpid()) + ".bt")).string();
  EXPECT_TRUE(tree.writeBinary(path));
  return path;
}

class OctomapCastRayAgreement : public ::testing::TestWithParam<std::string> {};

TEST_P(OctomapCastRayAgreement, PixelLabelsMatchLiboctomapCastRay) {
  const std::string path = write_room_map();
  octomap::OcTree tree(path);  // liboctomap's own reader: the oracle reads the same file
  const World world = load_octomap(path);
  std::filesystem::remove(path);
  std::string why;
  auto evaluator = evaluator_or_null(GetParam(), world, {.threads = 2}, why);
  if (!evaluator) VANTAGE_SKIP_UNAVAILABLE() << GetParam() << " unavailable: " << why;

  Camera camera;
  camera.width = 80;
  camera.height = 60;
  camera.fx = camera.fy = 70.0;
  camera.cx = 39.5;
  camera.cy = 29.5;
  camera.near = 0.01;
  PoseSampling sampling;
  sampling.margin = 0.3;
  const auto poses = sample_free_poses(world, 12, 5, sampling);
  std::uint64_t pixels = 0, agree = 0, occupied_seen = 0, unknown_seen = 0;
  for (const Pose& pose : poses) {
    const LabelImage image = evaluator->render(camera, pose);
    const Eigen::Vector3d eye = pose.translation();
    const octomap::point3d origin(float(eye.x()), float(eye.y()), float(eye.z()));
    for (int j = 0; j < camera.height; ++j)
      for (int i = 0; i < camera.width; ++i) {
        const Eigen::Vector3d d = pixel_ray_world(camera, pose, i, j).normalized();
        octomap::point3d end;
        const bool occupied = tree.castRay(origin, octomap::point3d(float(d.x()), float(d.y()), float(d.z())), end,
                                           /*ignoreUnknownCells=*/false, /*maxRange=*/-1.0);
        // castRay stops at the first occupied cell (true) or the first unknown cell (false); the unknown cells
        // beyond the map's extent are what Vantage calls leaving the world.
        PixelClass expected = PixelClass::background;
        if (occupied)
          expected = PixelClass::occupied;
        else if (world.voxel_at(Eigen::Vector3d(end.x(), end.y(), end.z())))
          expected = PixelClass::unknown;
        const std::size_t k = std::size_t(j) * camera.width + i;
        agree += image.classes[k] == expected;
        occupied_seen += expected == PixelClass::occupied;
        unknown_seen += expected == PixelClass::unknown;
        ++pixels;
      }
  }
  ASSERT_GT(occupied_seen, pixels / 4);
  ASSERT_GT(unknown_seen, pixels / 50);
  EXPECT_GE(double(agree) / double(pixels), 0.999) << agree << " of " << pixels << " pixels agree";
}

INSTANTIATE_TEST_SUITE_P(Backends, OctomapCastRayAgreement, ::testing::ValuesIn(backend_names()), backend_test_name);

}  // namespace
}  // namespace vantage
