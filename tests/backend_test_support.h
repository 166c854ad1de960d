// Shared by the test files that run GL backends: where this machine cannot run a backend (no EGL display), the
// tests skip with the reason instead of failing — unless VANTAGE_TESTS_REQUIRE_GL=1, which scripts/setup.sh sets
// for its test job because it has installed Mesa: a GL test that cannot run there is a broken set-up, and CI fails
// instead of passing on skips.
#pragma once

#include "engine/evaluator.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace vantage {

inline bool gl_tests_required() {
  const char* value = std::getenv("VANTAGE_TESTS_REQUIRE_GL");
  return value != nullptr && std::string_view(value) == "1";
}

// `VANTAGE_SKIP_UNAVAILABLE() << why;` in a test body or SetUp: a skip, or a fatal failure where GL is required.
#define VANTAGE_SKIP_UNAVAILABLE()                                                                              \
  return GTEST_MESSAGE_(::vantage::gl_tests_required()                                                        \
                            ? "Failed: VANTAGE_TESTS_REQUIRE_GL=1 and this backend cannot run"                 \
                            : "Skipped",                                                                      \
                        ::vantage::gl_tests_required() ? ::testing::TestPartResult::kFatalFailure              \
                                                       : ::testing::TestPartResult::kSkip)

// make_evaluator, or nullptr with BackendUnavailable's message in `why`.
inline std::unique_ptr<Evaluator> evaluator_or_null(std::string_view name, const World& world,
                                                    const BackendOptions& options, std::string& why) {
  try {
    return make_evaluator(name, world, options);
  } catch (const BackendUnavailable& unavailable) {
    why = unavailable.what();
    return nullptr;
  }
}

// GoogleTest names allow only letters, digits and '_': "egl-compute" runs as .../egl_compute.
inline std::string backend_test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

// A pinhole with its principal point at the image centre and a near plane close enough for small test worlds.
inline Camera centred_camera(int width = 64, int height = 48, double f = 50.0) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = f;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  camera.near = 0.01;
  camera.far = 100.0;
  return camera;
}

// A random room-like world: 40 boxes of every label on a free background, inside unknown-free bounds; with
// `plain_every_other_solid`, every other solid box has the plain texture (the grey render's conformance).
inline World random_room(std::mt19937_64& rng, bool plain_every_other_solid = false) {
  World world({-1.0, 0.5, 0.0}, 0.1, {36, 28, 18});
  std::uniform_int_distribution<int> x(0, 35), y(0, 27), z(0, 17), size(1, 6), kind(0, 5);
  for (int b = 0; b < 40; ++b) {
    const Eigen::Vector3i lo(x(rng), y(rng), z(rng));
    const Eigen::Vector3i hi = lo + Eigen::Vector3i(size(rng), size(rng), size(rng));
    const int k = kind(rng);
    const Cell cell = k <= 2 ? Cell::occupied() : k == 3 ? Cell::unknown() : Cell::landmark(std::uint16_t(1 + b));
    world.fill(lo, hi, cell);
    if (plain_every_other_solid)
      world.fill_texture(lo, hi, cell.is_solid() && b % 2 == 0 ? Texture::plain : Texture::noise);
  }
  return world;
}

// Each voxel free, occupied, unknown or a landmark at random: a ragged world without any large uniform part, where
// segments to voxel centres graze edges and corners of solid voxels everywhere.
inline World noisy_world(std::mt19937_64& rng, const Eigen::Vector3i& dims, double resolution,
                         double solid_fraction) {
  World world({-0.4, 0.3, -0.2}, resolution, dims);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const double r = unit(rng);
        if (r < solid_fraction * 0.8) world.set({x, y, z}, Cell::occupied());
        else if (r < solid_fraction) world.set({x, y, z}, Cell::landmark(std::uint16_t(1 + x % 5)));
        else if (r < solid_fraction + 0.2) world.set({x, y, z}, Cell::unknown());
      }
  return world;
}

// Looking along +x, tilted down by `tilt` (rad): image x along −y, image y down.
inline Pose looking_along_x_tilted(const Eigen::Vector3d& eye, double tilt) {
  const Eigen::Vector3d forward(std::cos(tilt), 0.0, -std::sin(tilt)), right(0.0, -1.0, 0.0);
  Pose pose = Pose::Identity();
  pose.linear().col(0) = right;
  pose.linear().col(1) = forward.cross(right);
  pose.linear().col(2) = forward;
  pose.translation() = eye;
  return pose;
}

// An occupied floor that is one merged quad (32 × 12 voxels at 0.1 m, one chunk) over a layer of unknown, with
// unknown voxels standing on it at random; and eight views of it from 0.3 m above through `grazing_camera`,
// whose 2-pixel tiles are a quarter radian wide, so that the floor's depth across one tile spans a metre.
inline World grazing_floor_world() {
  std::mt19937_64 rng(5);
  World world({0, 0, 0}, 0.1, {32, 12, 6});
  world.fill({0, 0, 0}, {32, 12, 1}, Cell::unknown());
  world.fill({0, 0, 1}, {32, 12, 2}, Cell::occupied());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int x = 4; x < 32; ++x)
    for (int y = 0; y < 12; ++y)
      if (unit(rng) < 0.3) world.set({x, y, 2}, Cell::unknown());
  return world;
}
inline Camera grazing_camera() { return centred_camera(16, 8, 8.0); }
inline std::vector<Pose> grazing_floor_poses() {
  std::vector<Pose> poses;
  for (int k = 0; k < 8; ++k)
    poses.push_back(looking_along_x_tilted({0.2 + 0.011 * k, 0.6 + 0.013 * k, 0.5 + 0.007 * k}, 0.175 + 0.004 * k));
  return poses;
}

// An occupied wall two voxels thick whose front face is a brick boundary (x = 8), unknown behind it, and four
// wide views of it from far enough back that whole bricks of the wall project into the image.
inline World wall_on_brick_boundary() {
  World world({0, 0, 0}, 0.1, {24, 16, 16});
  world.fill({8, 0, 0}, {10, 16, 16}, Cell::occupied());
  world.fill({10, 0, 0}, {24, 16, 16}, Cell::unknown());
  return world;
}
inline Camera wall_camera() { return centred_camera(32, 32, 8.0); }
inline std::vector<Pose> wall_poses() {
  std::vector<Pose> poses;
  for (int k = 0; k < 4; ++k)
    poses.push_back(looking_along_x_tilted(Eigen::Vector3d(0.7 + 0.6 * k, 7.6 + 0.3 * k, 8.3 - 0.2 * k) * 0.1, 0.0));
  return poses;
}

// A factory of the named backend, for the simulations' EvaluatorFactory (planners/episode.h).
inline std::function<std::unique_ptr<Evaluator>(const World&)> backend_factory(const std::string& name) {
  return [name](const World& world) { return make_evaluator(name, world); };
}

}  // namespace vantage
