// Visibility map (paper 000): the look-up table, incremental updates, local maxima; navigation; Bayes update.
#include "robots/navigation.h"
#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/visibility_map.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <numbers>

namespace vantage::planners::visibility_map {
namespace {

constexpr double kPi = std::numbers::pi;

Camera square_camera() {
  Camera c;
  c.width = c.height = 64;
  c.fx = c.fy = 32 / std::tan(16.5 * kPi / 180);  // 33° field of view
  c.cx = c.cy = 31.5;
  return c;
}

TEST(VisibilityMap, SinglePointVotesFormTheHollowSphere) {
  const World world(Eigen::Vector3d::Zero(), 0.05, {120, 120, 30}, Cell::free());
  const VisibilityGrid grid = make_visibility_grid(world, 0.1, {1.4, 1.0}, kPi / 10, -30 * kPi / 180, 45 * kPi / 180);
  const double r_min = 0.6, r_max = 2.6;
  VisibilityMap map(world, grid, square_camera(), r_min, r_max);
  const int cx = 30, cy = 30, vz = 3;  // point at the centre of cell (30, 30), z = 0.175
  map.add_point_votes(cx, cy, vz, 1);
  const Eigen::Vector3d point(3.05, 3.05, 0.175);
  int shell_positions = 0;
  for (int ix = 0; ix < grid.nx; ++ix)
    for (int iy = 0; iy < grid.ny; ++iy)
      for (int iz = 0; iz < 2; ++iz) {
        const Eigen::Vector3d p = grid.position(ix, iy, iz);
        const double d = (p - point).norm();
        int votes = 0;
        for (int ip = 0; ip < grid.n_pan; ++ip)
          for (int it = 0; it < int(grid.tilts.size()); ++it) votes += map.votes()[grid.index(ix, iy, iz, ip, it)];
        if (d < r_min || d > r_max) {
          EXPECT_EQ(votes, 0) << "outside the shell at distance " << d;
          continue;
        }
        // Depression angle from the camera to the point; the tilt bins (−30°, −18°..36°, 45°) ± half the field
        // of view reach −46.5°..61.5°, and 18° pan bins with a 33° field of view leave no gap in azimuth.
        const double depression = std::atan2(p.z() - point.z(), std::hypot(p.x() - point.x(), p.y() - point.y()));
        if (d > r_min + 0.05 && d < r_max - 0.05 && depression < 59 * kPi / 180) {
          ++shell_positions;
          EXPECT_GT(votes, 0) << "inside the shell at distance " << d << " without a vote";
        }
      }
  EXPECT_GT(shell_positions, 1000);
}

TEST(VisibilityMap, TiltBinsAreTheStepMultiplesPlusTheJointLimits) {
  const World world(Eigen::Vector3d::Zero(), 0.05, {20, 20, 20}, Cell::free());
  // HRP-2's head: tilt in [−30°, 45°], 18° steps: multiples −18°, 0°, 18°, 36°, and the limits −30° and 45°.
  const VisibilityGrid grid = make_visibility_grid(world, 0.1, {1.4}, kPi / 10, -30 * kPi / 180, 45 * kPi / 180);
  const std::vector<double> expected = {-30, -18, 0, 18, 36, 45};
  ASSERT_EQ(grid.tilts.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(grid.tilts[k] * 180 / kPi, expected[k], 1e-9);
  // Limits that are multiples add nothing: [−36°, 36°] gives −36°..36° in 18° steps.
  EXPECT_EQ(make_visibility_grid(world, 0.1, {1.4}, kPi / 10, -36 * kPi / 180, 36 * kPi / 180).tilts.size(), 5u);
}

World test_world() {
  World world(Eigen::Vector3d::Zero(), 0.05, {48, 40, 24}, Cell::unknown());
  world.fill({4, 4, 1}, {30, 30, 20}, Cell::free());
  world.fill({0, 0, 0}, {48, 40, 1}, Cell::occupied());
  return world;
}

TEST(VisibilityMap, IncrementalUpdateEqualsRecomputation) {
  World world = test_world();
  const VisibilityGrid grid = make_visibility_grid(world, 0.1, {1.0}, kPi / 10, -30 * kPi / 180, 45 * kPi / 180);
  VisibilityMap incremental(world, grid, square_camera(), 0.3, 1.2);
  incremental.update(world);
  world.fill({10, 10, 1}, {14, 14, 8}, Cell::occupied());  // a new box: its skin becomes surface
  world.fill({30, 4, 1}, {40, 30, 20}, Cell::free());      // explored space: the old boundary vanishes
  world.set({20, 20, 5}, Cell::landmark(1));
  incremental.update(world);
  VisibilityMap fresh(world, grid, square_camera(), 0.3, 1.2);
  fresh.recompute(world);
  EXPECT_EQ(incremental.surface_points(), fresh.surface_points());
  EXPECT_TRUE(incremental.votes() == fresh.votes());
  std::int64_t surface = 0;  // a direct count of unknown/solid voxels with a free 6-neighbour
  for (int z = 0; z < 24; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 48; ++x) {
        if (world.at({x, y, z}).is_free()) continue;
        bool free_neighbour = false;
        for (const Eigen::Vector3i& d : {Eigen::Vector3i(1, 0, 0), Eigen::Vector3i(-1, 0, 0), Eigen::Vector3i(0, 1, 0),
                                        Eigen::Vector3i(0, -1, 0), Eigen::Vector3i(0, 0, 1), Eigen::Vector3i(0, 0, -1)})
          free_neighbour |= world.contains(Eigen::Vector3i(x, y, z) + d) && world.at(Eigen::Vector3i(x, y, z) + d).is_free();
        surface += free_neighbour;
      }
  EXPECT_EQ(fresh.surface_points(), surface);
}

TEST(VisibilityMap, LocalMaximaOfASyntheticMap) {
  VisibilityGrid grid;
  grid.nx = 20;
  grid.ny = 20;
  grid.heights = {1.0};
  grid.n_pan = 8;
  grid.tilts = {0.0, 0.3};
  std::vector<std::int32_t> votes(grid.size(), 0);
  // Two peaks with slopes beside them, and one at pan bin 0 next to a lower one at bin 7 (wrap-around).
  votes[grid.index(5, 5, 0, 2, 0)] = 50;
  votes[grid.index(6, 5, 0, 2, 0)] = 40;
  votes[grid.index(15, 12, 0, 4, 1)] = 30;
  votes[grid.index(15, 13, 0, 4, 1)] = 29;
  votes[grid.index(10, 18, 0, 0, 0)] = 20;
  votes[grid.index(10, 18, 0, 7, 0)] = 19;
  votes[grid.index(0, 0, 0, 0, 0)] = 7;  // far from all: a maximum of its own
  votes[grid.index(1, 0, 0, 0, 0)] = 7;  // equal neighbour: the plateau keeps the lower index only
  const auto peaks = local_maxima(grid, votes, 3, 3);
  const std::vector<std::size_t> expected = {grid.index(0, 0, 0, 0, 0), grid.index(5, 5, 0, 2, 0),
                                             grid.index(10, 18, 0, 0, 0), grid.index(15, 12, 0, 4, 1)};
  auto sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(peaks, sorted);
  const CandidateSet set = extract_candidates(grid, votes, 3, 3, 2);
  ASSERT_EQ(set.candidates.size(), 2u);
  EXPECT_EQ(set.candidates[0].votes, 50);
  EXPECT_EQ(set.candidates[1].votes, 30);
  EXPECT_EQ(set.clusters, 4u);
}

TEST(VisibilityMap, LocalMaximaEqualABruteForceScanOfEveryWindow) {
  // Random votes with many ties, on grids whose pan circle is narrower than the window (it wraps onto itself) and
  // wider; the brute force takes each window cell by cell: a cell is a peak when it has votes, none in its window
  // has more, and no equal cell before it in index order within its window is a peak already.
  std::mt19937_64 rng(2512);
  for (const auto& [n_pan, rotation_window, translation_window] :
       std::vector<std::array<int, 3>>{{2, 3, 3}, {3, 5, 3}, {8, 3, 1}, {8, 3, 5}, {7, 1, 3}}) {
    VisibilityGrid grid;
    grid.nx = 9;
    grid.ny = 7;
    grid.heights = {1.0, 1.4};
    grid.n_pan = n_pan;
    grid.tilts = {0.0, 0.3, 0.6};
    std::vector<std::int32_t> votes(grid.size());
    std::uniform_int_distribution<int> value(-1, 12);
    for (auto& v : votes) v = value(rng);
    const int hr = rotation_window / 2, ht = translation_window / 2;
    std::vector<std::size_t> expected;
    std::vector<std::uint8_t> peak(votes.size(), 0);
    for (std::size_t i = 0; i < votes.size(); ++i) {
      if (votes[i] <= 0) continue;
      const auto c = grid.coords(i);
      bool is_peak = true;
      for (int dx = -ht; dx <= ht; ++dx)
        for (int dy = -ht; dy <= ht; ++dy)
          for (int dz = -ht; dz <= ht; ++dz)
            for (int dp = -hr; dp <= hr; ++dp)
              for (int dt = -hr; dt <= hr; ++dt) {
                const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz, t = c[4] + dt;
                if (x < 0 || y < 0 || z < 0 || t < 0 || x >= grid.nx || y >= grid.ny || z >= 2 || t >= 3) continue;
                const std::size_t j = grid.index(x, y, z, ((c[3] + dp) % n_pan + n_pan) % n_pan, t);
                if (votes[j] > votes[i] || (j < i && peak[j] && votes[j] == votes[i])) is_peak = false;
              }
      if (!is_peak) continue;
      peak[i] = 1;
      expected.push_back(i);
    }
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(local_maxima(grid, votes, rotation_window, translation_window), expected)
        << "n_pan " << n_pan << ", windows " << rotation_window << ", " << translation_window;
  }
}

TEST(Navigation, NavigationFunctionDistancesAndAStar) {
  using namespace robots;
  NavigationGrid grid;
  grid.step = 0.1;
  grid.nx = 10;
  grid.ny = 10;
  grid.cells.assign(100, NavCell::free);
  const auto at = [&](int x, int y) -> NavCell& { return grid.cells[std::size_t(y) * 10 + x]; };
  const auto nf = navigation_function(grid, {0, 0}, false);
  EXPECT_NEAR(nf[9], 0.9, 1e-9);                          // 9 straight steps
  EXPECT_NEAR(nf[99], 0.9 * std::numbers::sqrt2, 1e-9);   // 9 diagonal steps
  EXPECT_NEAR(nf[3 * 10 + 5], 0.2 + 0.3 * std::numbers::sqrt2, 1e-9);  // octile distance (5, 3)
  // A wall at x = 5 from y = 0 to 8: from (4, 0) to (6, 0) the way leads round its end at y = 9.
  for (int y = 0; y <= 8; ++y) at(5, y) = NavCell::blocked;
  const auto around = navigation_function(grid, {4, 0}, false);
  // Up x = 4 to y = 8 (8 steps), diagonal to (5, 9)? Corner cutting is forbidden, so (4,8)→(4,9)→(5,9)→(6,9)
  // then down... by symmetry: 4 → (4,8) 8 steps, 1 step to (4,9), 2 steps to (6,9), 1 step to (6,8), 8 down:
  // diagonals (4,8)->(5,9) cut the corner of (5,8), so they are not allowed; (5,9)->(6,8) likewise.
  EXPECT_NEAR(around[6], 0.1 * (8 + 1 + 2 + 1 + 8), 1e-9);
  const auto path = a_star(grid, {4, 0}, {6, 0}, false);
  ASSERT_TRUE(path);
  EXPECT_NEAR(path->length, around[6], 1e-9);
  EXPECT_EQ(path->cells.front(), Eigen::Vector2i(4, 0));
  EXPECT_EQ(path->cells.back(), Eigen::Vector2i(6, 0));
  // Unknown cells: passable for NF with allow_unknown, not for the walked path.
  for (int y = 0; y < 10; ++y) at(5, y) = NavCell::unknown;
  EXPECT_FALSE(a_star(grid, {4, 0}, {6, 0}, false));
  EXPECT_NEAR(navigation_function(grid, {4, 0}, true)[6], 0.2, 1e-9);
}

TEST(SimulatedDetector, ReturnsASeenTargetWithItsEq1LikelihoodAndMissesOnlyWhenAskedTo) {
  // 20 target points about 2.4 m ahead of the camera (eq. 1 with [0.6, 2.6]: m = 1.6, σ = 1, q ≈ 0.725), and
  // a frame with only 5 of them (below min_pixels = 10).
  robots::StereoFrame frame;
  frame.left_pose = Pose::Identity();
  for (int k = 0; k < 20; ++k) {
    frame.points.push_back({0.01 * k, 0.0, 2.4});
    frame.point_landmarks.push_back(1);
  }
  DetectorModel model;
  model.false_rate = 0.0;
  // The detection sits at the points' mean; its range is the mean of the points' ranges.
  double mean_range = 0;
  for (int k = 0; k < 20; ++k) mean_range += std::hypot(0.01 * k, 2.4) / 20;
  const double q = std::exp(-(mean_range - 1.6) * (mean_range - 1.6) / 2);
  SimulatedDetector detector(1, model, 5);
  int detected = 0;
  constexpr int kTrials = 4000;
  for (int t = 0; t < kTrials; ++t) {
    const auto detections = detector.detect(frame);
    EXPECT_EQ(detector.target_points(), 20);
    ASSERT_EQ(detections.size(), 1u);
    EXPECT_NEAR(detections[0].likelihood, q, 1e-12);
    EXPECT_FALSE(detections[0].false_alarm);
  }
  model.simulate_misses = true;
  SimulatedDetector missing(1, model, 6);
  for (int t = 0; t < kTrials; ++t) detected += int(missing.detect(frame).size());
  // Binomial(4000, 0.9·q ≈ 0.65): σ ≈ 0.0075 in the rate; about 5σ either side.
  EXPECT_NEAR(double(detected) / kTrials, model.detection_probability * q, 0.04);
  robots::StereoFrame few = frame;
  few.points.resize(5);
  few.point_landmarks.resize(5);
  EXPECT_TRUE(detector.detect(few).empty());
}

TEST(ProbabilityMap, BayesUpdateWithoutAndWithDetection) {
  World world(Eigen::Vector3d::Zero(), 0.05, {8, 8, 8}, Cell::free());
  world.set({2, 2, 2}, Cell::unknown());
  world.set({6, 6, 6}, Cell::unknown());
  world.set({6, 6, 5}, Cell::unknown());  // next to (6,6,6), never imaged
  ProbabilityMap map(world);
  EXPECT_NEAR(map.probability({2, 2, 2}), 1.0 / 3, 1e-12);
  DetectorModel model;
  model.detection_probability = 0.9;
  model.min_range = 1.0;
  model.max_range = 3.0;  // eq. 1 peaks (g = 1) at range 2
  robots::MapUpdate seen;
  seen.hit_voxels = {{2, 2, 2}};
  seen.hit_ranges = {2.0};
  map.update(world, seen, {}, model);
  // Not detected although imaged at the best range: w = 1·(1 − 0.9) there, 1 elsewhere.
  EXPECT_NEAR(map.probability({2, 2, 2}), 0.1 / 2.1, 1e-9);
  EXPECT_NEAR(map.probability({6, 6, 6}), 1.0 / 2.1, 1e-9);
  // A view imaging (2,2,2) and (6,6,6), both at range 2, with a detection at the centre of (6,6,6); σ so small
  // that the kernel is 1/norm there. The ratio of an imaged voxel is (1 − a(v)) + P_d·q·K/floor with
  // floor = f/|imaged|; a voxel the view did not image cannot have made the detection (a(v) = 0): its ratio is 1,
  // however close it lies.
  model.location_sigma = 0.01;
  model.false_rate = 0.1;
  seen.hit_voxels = {{2, 2, 2}, {6, 6, 6}};
  seen.hit_ranges = {2.0, 2.0};
  const Eigen::Vector3d y = world.centre({6, 6, 6});
  map.update(world, seen, {{y, 1.0, false}}, model);
  const double norm = std::pow(2 * kPi * 1e-4, 1.5) / std::pow(0.05, 3);
  const double w222 = 0.1 * 0.1, w666 = 1.0 * (0.1 + 0.9 / norm / (0.1 / 2)), w665 = 1.0;
  const double total = w222 + w666 + w665;
  EXPECT_NEAR(map.probability({6, 6, 6}), w666 / total, 1e-9);
  EXPECT_NEAR(map.probability({6, 6, 5}), w665 / total, 1e-9);
  EXPECT_NEAR(map.probability({2, 2, 2}), w222 / total, 1e-9);
  // Freed voxels drop out.
  world.set({2, 2, 2}, Cell::free());
  world.set({6, 6, 5}, Cell::free());
  map.update(world, {}, {}, model);
  EXPECT_NEAR(map.probability({6, 6, 6}), 1.0, 1e-12);
}

}  // namespace
}  // namespace vantage::planners::visibility_map

namespace vantage::planners::visibility_map {
namespace {

TEST(ProbabilityMap, NegativeViewsAndSystematicSampling) {
  World world(Eigen::Vector3d::Zero(), 0.05, {4, 4, 6}, Cell::free());
  world.set({0, 0, 1}, Cell::unknown());
  world.set({1, 0, 2}, Cell::unknown());
  world.set({2, 0, 3}, Cell::unknown());
  world.set({3, 0, 0}, Cell::occupied());
  // Two voxels imaged without a detection at the detector's best range (eq. 1 = 1 at 1.6 m), P_d = 2/3: their
  // weight falls to 1/3 of the other two, so p = 1/8 and 3/8.
  ProbabilityMap p(world);
  DetectorModel model;
  model.detection_probability = 2.0 / 3.0;
  model.min_range = 0.6;
  model.max_range = 2.6;
  robots::MapUpdate seen;
  seen.hit_voxels = {{2, 0, 3}, {3, 0, 0}};
  seen.hit_ranges = {1.6, 1.6};
  p.update(world, seen, {}, model);
  EXPECT_NEAR(p.probability({0, 0, 1}), 3.0 / 8, 1e-12);
  EXPECT_NEAR(p.probability({1, 0, 2}), 3.0 / 8, 1e-12);
  EXPECT_NEAR(p.probability({2, 0, 3}), 1.0 / 8, 1e-12);
  EXPECT_NEAR(p.probability({3, 0, 0}), 1.0 / 8, 1e-12);
  // 8 systematic draws (steps of 1/8 of the mass from offset 0.5/8) land 1, 3, 3, 1 times on the voxels in index
  // order (z-major): (3,0,0) first, then (0,0,1), (1,0,2), (2,0,3).
  const auto draws = p.systematic_sample(8, 0.5);
  ASSERT_EQ(draws.size(), 4u);
  EXPECT_EQ(draws[0].first, Eigen::Vector3i(3, 0, 0));
  EXPECT_NEAR(draws[0].second, 1.0 / 8, 1e-12);
  EXPECT_EQ(draws[1].first, Eigen::Vector3i(0, 0, 1));
  EXPECT_NEAR(draws[1].second, 3.0 / 8, 1e-12);
  EXPECT_NEAR(draws[2].second, 3.0 / 8, 1e-12);
  EXPECT_EQ(draws[3].first, Eigen::Vector3i(2, 0, 3));
  // Two draws: one per half of the mass, so the light voxels are skipped.
  const auto two = p.systematic_sample(2, 0.5);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].first, Eigen::Vector3i(0, 0, 1));
  EXPECT_EQ(two[1].first, Eigen::Vector3i(1, 0, 2));
}

TEST(ProbabilityMap, TheMostProbablePlaceIsOneOnlyWhereTheLargestPIsNotSharedFarApart) {
  World world(Eigen::Vector3d::Zero(), 0.05, {6, 6, 6}, Cell::free());
  EXPECT_FALSE(ProbabilityMap(world).most_probable());  // no mass at all
  world.set({1, 1, 1}, Cell::unknown());
  world.set({4, 4, 4}, Cell::unknown());
  ProbabilityMap p(world);
  // Uniform prior: (1,1,1) and (4,4,4) share the largest p three voxels apart, so neither is "the" place (the
  // first in index order would have been reported, near the grid's corner).
  EXPECT_FALSE(p.most_probable());
  // Imaged at the detector's best range without a detection: (1,1,1) loses mass, (4,4,4) is the place.
  DetectorModel model;
  model.min_range = 1.0;
  model.max_range = 3.0;
  robots::MapUpdate seen;
  seen.hit_voxels = {{1, 1, 1}};
  seen.hit_ranges = {2.0};
  p.update(world, seen, {}, model);
  EXPECT_EQ(p.most_probable(), std::optional(Eigen::Vector3i(4, 4, 4)));
  // A neighbour sharing the largest p is still the same place: the first of the two in index order.
  world.set({4, 4, 5}, Cell::unknown());
  ProbabilityMap neighbours(world);
  neighbours.update(world, seen, {}, model);
  EXPECT_EQ(neighbours.most_probable(), std::optional(Eigen::Vector3i(4, 4, 4)));
}

TEST(ProbabilityMap, AVoxelFreedAndOccupiedAgainGetsItsWeightBack) {
  World world(Eigen::Vector3d::Zero(), 0.05, {4, 4, 4}, Cell::free());
  world.set({1, 1, 1}, Cell::unknown());
  world.set({2, 2, 2}, Cell::unknown());
  ProbabilityMap p(world);
  DetectorModel model;
  model.min_range = 0.6;
  model.max_range = 2.6;
  // First imaged without a detection at the best range (P_d 0.9, eq. 1 = 1): its weight falls to 0.1.
  robots::MapUpdate seen;
  seen.hit_voxels = {{1, 1, 1}};
  seen.hit_ranges = {1.6};
  p.update(world, seen, {}, model);
  EXPECT_NEAR(p.probability({1, 1, 1}), 0.1 / 1.1, 1e-12);
  world.set({1, 1, 1}, Cell::free());
  p.update(world, {}, {}, model);
  EXPECT_EQ(p.probability({1, 1, 1}), 0.0);
  world.set({1, 1, 1}, Cell::occupied());  // later hits outvoted the misses: back to what it had, not to the prior
  p.update(world, {}, {}, model);
  EXPECT_NEAR(p.probability({1, 1, 1}), 0.1 / 1.1, 1e-12);
}

}  // namespace
}  // namespace vantage::planners::visibility_map
