// The grey render (engine/surface_texture.h): the texture is fixed to the world (a point seen from two poses has
// one grey level), plain faces are constant and noise faces are not, and every backend renders the reference's
// grey image.
#include "engine/error.h"
#include "engine/evaluator.h"
#include "engine/image_io.h"
#include "engine/pose_sampling.h"
#include "engine/surface_texture.h"

#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <set>

namespace vantage {
namespace {


// The camera at `position` whose pixel (i, j) looks straight at `target` (the centre of its ray passes through it),
// turned by `roll` about that ray.
Pose pose_seeing_at_pixel(const Camera& camera, const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                          int i, int j, double roll) {
  Pose pose = pose_looking_at(position, target);  // target on the optical axis
  const Eigen::Vector3d ray = camera.ray_direction(i, j).normalized();
  // Q takes the pixel's ray onto the optical axis, the roll keeps it there: R·Rz·Q·ray = R·z, towards the target.
  const Eigen::Matrix3d q = Eigen::Quaterniond::FromTwoVectors(ray, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.linear() = pose.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() * q;
  return pose;
}

std::size_t index(const Camera& camera, int i, int j) {
  return std::size_t(j) * std::size_t(camera.width) + std::size_t(i);
}

// A 3 × 3 × 2 m world at 5 cm with one noise box, x, y in [1, 2], z in [0, 1].
World box_world() {
  World world({0, 0, 0}, 0.05, {60, 60, 40});
  world.fill({20, 20, 0}, {40, 40, 20}, Cell::occupied());
  return world;
}

double standard_deviation(const std::vector<int>& values) {
  double mean = 0, square = 0;
  for (const int v : values) mean += v;
  mean /= double(values.size());
  for (const int v : values) square += (v - mean) * (v - mean);
  return std::sqrt(square / double(values.size()));
}

// The longer side of pixel (i, j)'s footprint on the plane x[axis] = plane: the exact intersections of the rays
// through (i ± h, j) and (i, j ± h) with the plane, differenced numerically (no closed form shared with the
// engine).
double footprint_on_plane(const Camera& camera, const Pose& pose, int i, int j, int axis, double plane) {
  const auto hit = [&](double u, double v) {
    const Eigen::Vector3d ray = pose.linear() * camera.ray_direction(u, v);
    return Eigen::Vector3d(pose.translation() + ray * ((plane - pose.translation()[axis]) / ray[axis]));
  };
  const double h = 1e-3;
  return std::max((hit(i + h, j) - hit(i - h, j)).norm(), (hit(i, j + h) - hit(i, j - h)).norm()) / (2 * h);
}

TEST(NoiseTexture, APixelAveragesAwayOctavesFinerThanItsFootprint) {
  // A footprint below half the finest cell (1.5 cm) shows every octave, as a point does; one beyond the
  // coarsest cell (16 cm) none: the face's mean grey; the fine grain fades first, so the spread over many points
  // falls as the footprint grows.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(0.0, 5.0);
  std::vector<double> spread;
  for (const double footprint : {0.002, 0.02, 0.06, 0.2}) {
    std::vector<int> levels;
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d point(coordinate(rng), coordinate(rng), 1.0);
      const int level = noise_grey(point, Face::pos_z, footprint);
      levels.push_back(level);
      if (footprint == 0.002) {
        EXPECT_EQ(level, noise_grey(point, Face::pos_z));
      }
      if (footprint == 0.2) {
        EXPECT_EQ(level, 128 + 19);  // the mean and the +z face's shade
      }
    }
    spread.push_back(standard_deviation(levels));
  }
  EXPECT_GT(spread[0], spread[1]);
  EXPECT_GT(spread[1], spread[2]);
  EXPECT_GT(spread[2], spread[3]);
}

TEST(SurfaceTexture, APointSeenFromTwoPosesHasOneGreyLevel) {
  // Points on three faces of the box, each seen from two random cameras on the face's side of its plane (so the
  // box cannot hide it), each at a random pixel of a random roll: the pixel's ray passes through the point by
  // construction, so the two pixels sample the texture at the same world point (to ~1e-12 m). Each pixel shows the
  // texture there as averaged over its footprint (worked out here from the rays through the pixel's neighbours);
  // the noise changes by far less than a grey level over 1e-12 m, so a level differs from that only where the
  // value lies that close to a rounding boundary: by at most 1. Two views with footprints too small to average any
  // octave away (below 1.5 cm / 2) see one level.
  const World world = box_world();
  // Every other point through a long lens, whose footprints (1 to 4 mm) average nothing away.
  const Camera wide = centred_camera(64, 48, 50.0), narrow = centred_camera(64, 48, 500.0);
  auto evaluator = make_evaluator("reference", world, {.threads = 2});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> in_face(1.07, 1.93), up(0.07, 0.93), pixel_x(2, 61), pixel_y(2, 45);
  std::uniform_real_distribution<double> roll(-3.1, 3.1), unit(0.0, 1.0);
  // A uniform point of the box [lo, hi].
  const auto within = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return Eigen::Vector3d(lo.x() + (hi.x() - lo.x()) * unit(rng), lo.y() + (hi.y() - lo.y()) * unit(rng),
                           lo.z() + (hi.z() - lo.z()) * unit(rng));
  };
  std::set<int> levels;
  int points = 0, sharp_pairs = 0, sharp_and_equal = 0;
  for (const Face face : {Face::pos_x, Face::pos_z, Face::neg_y}) {
    for (int n = 0; n < 8; ++n) {
      Eigen::Vector3d point;
      std::function<Eigen::Vector3d()> camera_position;
      switch (face) {
        case Face::pos_x:
          point = {2.0, in_face(rng), up(rng)};
          camera_position = [&] { return within({2.3, 0.2, 0.1}, {2.9, 2.8, 1.9}); };
          break;
        case Face::pos_z:
          point = {in_face(rng), in_face(rng), 1.0};
          camera_position = [&] { return within({0.2, 0.2, 1.3}, {2.8, 2.8, 1.9}); };
          break;
        default:
          point = {in_face(rng), 1.0, up(rng)};
          camera_position = [&] { return within({0.2, 0.1, 0.1}, {2.8, 0.7, 1.9}); };
          break;
      }
      int grey[2];
      double footprint[2];
      const Camera& camera = n % 2 ? wide : narrow;
      for (int view = 0; view < 2; ++view) {
        const int i = int(pixel_x(rng)), j = int(pixel_y(rng));
        const Pose pose = pose_seeing_at_pixel(camera, camera_position(), point, i, j, roll(rng));
        const LabelImage image = evaluator->render(camera, pose);
        ASSERT_EQ(image.classes[index(camera, i, j)], PixelClass::occupied) << n;
        const Eigen::Vector3d hit = pose * (camera.ray_direction(i, j) * double(image.depths[index(camera, i, j)]));
        ASSERT_LT((hit - point).norm(), 1e-5) << "the pixel's ray misses the point";
        grey[view] = shade_texture(world, camera, pose, image).pixels[index(camera, i, j)];
        const int axis = int(face) / 2;
        footprint[view] = footprint_on_plane(camera, pose, i, j, axis, point[axis]);
        EXPECT_LE(std::abs(grey[view] - int(noise_grey(point, face, footprint[view]))), 1)
            << "face " << int(face) << " point " << point.transpose() << " footprint " << footprint[view];
      }
      if (std::max(footprint[0], footprint[1]) < 0.0075) {
        EXPECT_LE(std::abs(grey[0] - grey[1]), 1) << "face " << int(face) << " point " << point.transpose();
        ++sharp_pairs;
        sharp_and_equal += grey[0] == grey[1];
      }
      levels.insert(grey[0]);
      ++points;
    }
  }
  EXPECT_GE(sharp_pairs, 1) << "no pair of views sharp enough to compare";
  EXPECT_GE(sharp_and_equal, sharp_pairs - 1);
  EXPECT_GE(levels.size(), std::size_t(points / 2)) << "the points should not all look alike";
}

TEST(SurfaceTexture, PlainFacesAreConstantAndNoiseFacesVary) {
  // Two boxes side by side, seen from above and in front so that three faces of each show: landmark 1 is plain,
  // landmark 2 noise (the ids tell the pixels apart).
  World world({0, 0, 0}, 0.05, {80, 80, 40});
  world.fill({20, 20, 0}, {36, 36, 16}, Cell::landmark(1));
  world.fill_texture({20, 20, 0}, {36, 36, 16}, Texture::plain);
  world.fill({44, 20, 0}, {60, 36, 16}, Cell::landmark(2));
  const Camera camera = centred_camera(160, 120, 120.0);
  const Pose pose = pose_looking_at({0.6, 0.2, 1.6}, {2.0, 1.4, 0.4});
  auto evaluator = make_evaluator("reference", world, {.threads = 2});
  const LabelImage image = evaluator->render(camera, pose);
  const GreyImage grey = render_grey(*evaluator, world, camera, pose);
  ASSERT_EQ(grey.width, camera.width);
  ASSERT_EQ(grey.height, camera.height);
  ASSERT_EQ(grey.pixels.size(), std::size_t(camera.pixel_count()));

  // From (0.6, 0.2, 1.6) the plain box shows its −x, −y and +z faces, each one constant.
  // The noise box (x in [2.2, 3.0], y in [1.0, 1.8], z in [0, 0.8]) shows the same three faces; its pixels are
  // sorted by the face plane their hit point lies on.
  std::map<int, int> plain_levels;
  std::map<Face, std::vector<int>> noise_levels;
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const std::size_t k = index(camera, i, j);
      if (image.classes[k] == PixelClass::background) {
        EXPECT_EQ(grey.pixels[k], kBackgroundGrey);
      }
      if (image.classes[k] != PixelClass::landmark) continue;
      if (image.landmark_ids[k] == 1) {
        ++plain_levels[grey.pixels[k]];
        continue;
      }
      const Eigen::Vector3d hit = pose * (camera.ray_direction(i, j) * double(image.depths[k]));
      if (std::abs(hit.x() - 2.2) < 1e-4) noise_levels[Face::neg_x].push_back(grey.pixels[k]);
      if (std::abs(hit.y() - 1.0) < 1e-4) noise_levels[Face::neg_y].push_back(grey.pixels[k]);
      if (std::abs(hit.z() - 0.8) < 1e-4) noise_levels[Face::pos_z].push_back(grey.pixels[k]);
    }
  const std::map<int, int>::size_type faces = 3;
  ASSERT_EQ(plain_levels.size(), faces);
  for (const Face face : {Face::neg_x, Face::neg_y, Face::pos_z}) {
    ASSERT_TRUE(plain_levels.count(plain_grey(face))) << "face " << int(face);
    EXPECT_GT(plain_levels[plain_grey(face)], 100) << "face " << int(face);
  }
  // Noise: a spread that a matcher can use on every face (the texture's is about 38 levels; the few hundred
  // pixels of a face sample a few 16 cm cells only, hence the margin).
  for (const Face face : {Face::neg_x, Face::neg_y, Face::pos_z}) {
    ASSERT_GT(noise_levels[face].size(), 200u) << "face " << int(face);
    EXPECT_GT(standard_deviation(noise_levels[face]), 20.0) << "face " << int(face);
  }
}

// A noise floor filling the view of a stereo camera (320 × 240, f = 540 px): from the nearest to the farthest
// distance the matcher works at (0.4 to 5 m), nearly every 9 × 9 block (an SGBM window) has texture, and the image
// as a whole spreads over the grey range.
TEST(SurfaceTexture, NoiseHasTextureInSmallBlocksFromNearToFar) {
  for (const double distance : {0.4, 1.5, 5.0}) {
    World world({0, 0, 0}, 0.05, {200, 200, 120});
    world.fill({0, 0, 0}, {200, 200, 1}, Cell::occupied());  // a floor at z in [0, 0.05]
    const Camera camera = centred_camera(321, 241, 540.0);
    // Looking straight down, slightly turned, so that the lattice and the image rows are not aligned.
    Pose pose = pose_from_pan_tilt({5.0, 5.0, 0.05 + distance}, 0.3, std::numbers::pi / 2 - 1e-3);
    auto evaluator = make_evaluator("embree", world, {.threads = 2});
    const GreyImage grey = render_grey(*evaluator, world, camera, pose);
    std::vector<int> all(grey.pixels.begin(), grey.pixels.end());
    EXPECT_GT(standard_deviation(all), 25.0) << distance << " m";
    std::vector<double> block_spread;
    for (int j0 = 0; j0 + 9 <= camera.height; j0 += 9)
      for (int i0 = 0; i0 + 9 <= camera.width; i0 += 9) {
        std::vector<int> block;
        for (int j = j0; j < j0 + 9; ++j)
          for (int i = i0; i < i0 + 9; ++i) block.push_back(grey.pixels[index(camera, i, j)]);
        block_spread.push_back(standard_deviation(block));
      }
    std::sort(block_spread.begin(), block_spread.end());
    // Measured: 5 % of the blocks below 2.1, 8.0 and 18.7 levels at 0.4, 1.5 and 5 m; medians 6.8, 20 and 30.
    // Smooth noise has flat spots near its extrema, which a block at 0.4 m (6.7 mm across) can fall into; SGBM's
    // path aggregation carries the match across them.
    EXPECT_GE(block_spread[block_spread.size() / 20], 1.5) << distance << " m";
    EXPECT_GE(block_spread[block_spread.size() / 2], 5.0) << distance << " m";
  }
}

TEST(SurfaceTexture, ShadeRefusesARenderOfAnotherSize) {
  const World world = box_world();
  const Camera camera = centred_camera(64, 48, 50.0);
  LabelImage image;
  image.width = 32;
  image.height = 48;
  EXPECT_THROW(shade_texture(world, camera, Pose::Identity(), image), std::invalid_argument);
}

TEST(SurfaceTexture, GreyPngHoldsTheLevels) {
  const std::vector<std::uint8_t> levels{0, 17, 128, 255, 96, 3};
  const std::string png = encode_grey_png(3, 2, levels);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_THROW(encode_grey_png(4, 2, levels), std::invalid_argument);
}

// --- every backend renders the reference's grey image ---


class GreyConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const World probe({0, 0, 0}, 1.0, {1, 1, 1});
    if (!evaluator_or_null(GetParam(), probe, {.threads = 2}, skip_reason_))
      VANTAGE_SKIP_UNAVAILABLE() << GetParam() << " unavailable: " << skip_reason_;
  }
  std::string skip_reason_;
};

// Identical to the reference for embree; for the GL backends, whose labels the conformance suite holds to the
// reference's on 99.9 % of pixels (AgreesWithTheReferenceOnRandomWorlds) and whose depths to 1e-5 m, the same
// share of identical grey pixels. A depth error of 1e-5 m picks the same voxel face (the shading moves 2 % of a
// voxel along the ray to find it) and the point is recomputed on that face, so the grey levels differ only where
// the labels do or at a face's very edge.
TEST_P(GreyConformance, RendersTheReferenceGreyImage) {
  if (GetParam() == "reference") GTEST_SKIP() << "the reference is the oracle";
  std::mt19937_64 rng(20261212);
  std::uint64_t pixels = 0, same = 0, textured = 0;
  for (int w = 0; w < 4; ++w) {
    const World world = random_room(rng, /*plain_every_other_solid=*/true);
    const auto poses = random_free_poses(world, 12, rng);
    Camera camera = centred_camera(64, 48, 45.0);
    camera.near = 0.05;
    camera.min_range = 0.2;
    camera.max_range = 2.5;
    auto reference = make_evaluator("reference", world, {.threads = 2});
    auto backend = make_evaluator(GetParam(), world, {.threads = 2});
    for (const Pose& pose : poses) {
      const GreyImage expected = render_grey(*reference, world, camera, pose);
      const GreyImage actual = render_grey(*backend, world, camera, pose);
      ASSERT_EQ(actual.pixels.size(), expected.pixels.size());
      for (std::size_t k = 0; k < expected.pixels.size(); ++k) {
        same += expected.pixels[k] == actual.pixels[k];
        textured += expected.pixels[k] != kBackgroundGrey && expected.pixels[k] != kUnknownGrey;
      }
      pixels += expected.pixels.size();
    }
  }
  ASSERT_GT(textured, pixels / 10) << "the views should see solid surfaces";
  if (GetParam() == "embree") EXPECT_EQ(same, pixels) << pixels - same << " pixels differ";
  else EXPECT_GE(double(same) / double(pixels), 0.999) << same << " of " << pixels << " pixels agree";
}

INSTANTIATE_TEST_SUITE_P(Backends, GreyConformance, ::testing::ValuesIn(backend_names()), backend_test_name);

}  // namespace
}  // namespace vantage
