// Every backend's volumetric counts against a brute-force oracle that shares no counting code with the engine: it
// visits every voxel of a small world, projects its centre with its own arithmetic, applies the frustum and range
// rules as written in engine/view_counting.h, and decides visibility by testing the segment against every solid
// voxel's open box in exact rational arithmetic (no walk at all). The rule (engine/segment_visibility.h): the
// segment from the eye, rounded to 1/1024 of a voxel, to the centre of v must pass through the interior of no
// solid voxel other than v; touching faces, edges and corners does not block.
//
// Worlds: random noisy labels on every voxel (ragged like a real scan, so segments graze edges and corners
// everywhere), and hand-placed eyes on voxel corners whose segments tie exactly at edges, with cameras whose
// image borders, near and far planes and recognition range fall exactly on voxel centres.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/evaluator.h"
#include "engine/pose_sampling.h"
#include "engine/seen_voxels.h"
#include "engine/view_counting.h"
#include "tests/backend_test_support.h"

namespace vantage {
namespace {

__extension__ using Int128 = __int128;  // exact products of 64-bit lattice coordinates

struct OracleCounts {
  std::uint64_t unknown_voxels = 0;
  double weighted_sum = 0.0;
  std::uint64_t hidden = 0;  // candidates in view and range that a solid voxel hides
};

// True when the open segment part with t in [0, 1] of e + t·d (lattice units, 1024 per voxel) meets the open box
// (1024·w, 1024·(w + 1)) of voxel w: the slab intervals of t, compared as fractions.
bool segment_meets_open_box(const std::int64_t e[3], const std::int64_t d[3], const Eigen::Vector3i& w) {
  // The interval along each axis is (lo_num/den, hi_num/den) with den > 0; the running bounds start at [0, 1].
  Int128 low_num = 0, low_den = 1, high_num = 1, high_den = 1;
  bool low_open = false, high_open = false;  // t = 0 and t = 1 themselves belong to the segment
  for (int a = 0; a < 3; ++a) {
    const std::int64_t box_lo = std::int64_t(w[a]) * 1024, box_hi = box_lo + 1024;
    if (d[a] == 0) {
      if (!(e[a] > box_lo && e[a] < box_hi)) return false;
      continue;
    }
    Int128 num_lo = box_lo - e[a], num_hi = box_hi - e[a], den = d[a];
    if (den < 0) {
      std::swap(num_lo, num_hi);
      num_lo = -num_lo;
      num_hi = -num_hi;
      den = -den;
    }
    // Open: t must exceed num_lo/den and stay below num_hi/den.
    if (num_lo * low_den >= low_num * den) {  // num_lo/den ≥ low: the strict bound replaces it
      low_num = num_lo;
      low_den = den;
      low_open = true;
    }
    if (num_hi * high_den <= high_num * den) {
      high_num = num_hi;
      high_den = den;
      high_open = true;
    }
  }
  const Int128 lhs = low_num * high_den, rhs = high_num * low_den;
  return low_open || high_open ? lhs < rhs : lhs <= rhs;
}

// The eye on the rule's lattice, by the oracle's own arithmetic.
void oracle_eye(const World& world, const Eigen::Vector3d& eye, std::int64_t e[3]) {
  for (int a = 0; a < 3; ++a)
    e[a] = std::int64_t(std::round((eye[a] - world.origin()[a]) / world.resolution() * 1024.0));
}

std::vector<Eigen::Vector3i> solid_voxels(const World& world) {
  std::vector<Eigen::Vector3i> solids;
  const Eigen::Vector3i dims = world.dims();
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x)
        if (world.at({x, y, z}).is_solid()) solids.emplace_back(x, y, z);
  return solids;
}

// The rule by brute force: no solid voxel but v has its open box met by the segment.
bool oracle_visible(const std::int64_t e[3], const std::vector<Eigen::Vector3i>& solids, const Eigen::Vector3i& v) {
  std::int64_t d[3];
  for (int a = 0; a < 3; ++a) d[a] = std::int64_t(v[a]) * 1024 + 512 - e[a];
  for (const Eigen::Vector3i& s : solids)
    if (s != v && segment_meets_open_box(e, d, s)) return false;
  return true;
}

// `excluded` (voxel indices of the world, for marginal counts): voxels that do not count. `counted`: gets the
// index of every voxel counted.
OracleCounts oracle(const World& world, const Camera& camera, const Pose& pose, RangeWeighting weighting,
                    const std::set<std::int64_t>* excluded = nullptr, std::set<std::int64_t>* counted = nullptr) {
  const Eigen::Isometry3d camera_from_world = pose.inverse();
  const Eigen::Vector3d eye = pose.translation();
  std::int64_t e[3];
  oracle_eye(world, eye, e);
  const std::vector<Eigen::Vector3i> solids = solid_voxels(world);
  const Eigen::Vector3i dims = world.dims();
  OracleCounts counts;
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Eigen::Vector3i v(x, y, z);
        const bool unknown = world.at(v).label == Label::unknown;
        const double weight = world.has_weights() ? world.weight(v) : (unknown ? 1.0 : 0.0);
        if (!unknown && weight == 0.0) continue;
        if (excluded && excluded->count(world.voxel_index(v))) continue;
        const Eigen::Vector3d centre =
            world.origin() + world.resolution() * (v.cast<double>() + Eigen::Vector3d::Constant(0.5));
        const Eigen::Vector3d p = camera_from_world * centre;
        if (!(p.z() >= camera.near && p.z() <= camera.far)) continue;
        const double u = camera.cx + camera.fx * (p.x() / p.z()), w = camera.cy + camera.fy * (p.y() / p.z());
        if (!(u >= -0.5 && u < camera.width - 0.5 && w >= -0.5 && w < camera.height - 0.5)) continue;
        const double range = (centre - eye).norm();
        if (!(range >= camera.min_range && range <= camera.max_range)) continue;
        if (!oracle_visible(e, solids, v)) {
          ++counts.hidden;
          continue;
        }
        if (counted) counted->insert(world.voxel_index(v));
        if (unknown) ++counts.unknown_voxels;
        if (weight != 0.0) {
          double factor = 1.0;
          if (weighting == RangeWeighting::gaussian) {
            const double mean = (camera.min_range + camera.max_range) / 2,
                         sigma = (camera.max_range - camera.min_range) / 2;
            factor = std::exp(-(range - mean) * (range - mean) / (2 * sigma * sigma));
          }
          counts.weighted_sum += weight * factor;
        }
      }
  return counts;
}

class VolumetricOracle : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const World probe({0, 0, 0}, 1.0, {1, 1, 1});
    if (!evaluator_or_null(GetParam(), probe, {.threads = 2}, skip_reason_))
      VANTAGE_SKIP_UNAVAILABLE() << GetParam() << " unavailable: " << skip_reason_;
  }
  // The backend's counts of every pose against the oracle's: unknown_voxels to the unit, weighted_sum to the
  // rounding of its summation order. Returns the oracle's totals of visible unknown and of hidden candidates, so
  // that callers can check the cases are not empty.
  std::pair<std::uint64_t, std::uint64_t> expect_oracle_counts(const World& world, const Camera& camera,
                                                               const std::vector<Pose>& poses, RangeWeighting weighting,
                                                               const std::string& what) {
    auto backend = make_evaluator(GetParam(), world, {.threads = 2});
    const auto counts = backend->evaluate(camera, poses, {.volumetric = true, .range_weighting = weighting});
    std::uint64_t visible = 0, hidden = 0;
    for (std::size_t p = 0; p < poses.size(); ++p) {
      if (counts[p].status != PoseStatus::ok) continue;
      const OracleCounts expected = oracle(world, camera, poses[p], weighting);
      EXPECT_EQ(counts[p].unknown_voxels, expected.unknown_voxels) << what << ", pose " << p;
      EXPECT_NEAR(counts[p].weighted_sum, expected.weighted_sum, 1e-9 * std::max(1.0, expected.weighted_sum))
          << what << ", pose " << p;
      visible += expected.unknown_voxels;
      hidden += expected.hidden;
    }
    return {visible, hidden};
  }
  std::string skip_reason_;
};

TEST_P(VolumetricOracle, RandomNoisyWorlds) {
  std::mt19937_64 rng(20261215);
  Camera camera = centred_camera(40, 30, 30.0);
  camera.near = 0.05;
  for (int w = 0; w < 3; ++w) {
    World world = noisy_world(rng, {26, 22, 14}, 0.1, 0.05 + 0.03 * w);
    // A weight layer on a third of the voxels, solid ones included, in the last world.
    if (w == 2) {
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      for (int z = 0; z < 14; ++z)
        for (int y = 0; y < 22; ++y)
          for (int x = (y + z) % 3; x < 26; x += 3) world.set_weight({x, y, z}, float(unit(rng)));
    }
    camera.min_range = w == 1 ? 0.3 : 0.0;
    camera.max_range = w == 1 ? 1.2 : std::numeric_limits<double>::infinity();
    const auto weighting = w == 1 ? RangeWeighting::gaussian : RangeWeighting::none;
    const auto poses = random_free_poses(world, 20, rng);
    const auto [visible, hidden] =
        expect_oracle_counts(world, camera, poses, weighting, "noisy world " + std::to_string(w));
    EXPECT_GT(visible, 50u);
    EXPECT_GT(hidden, 50u);
  }
}

TEST_P(VolumetricOracle, EyesOnVoxelCornersAndBordersOnVoxelCentres) {
  // Resolution 0.25 m and origin 0: voxel corners and centres are exact in binary, so eyes on corners give
  // segments through voxel edges and corners exactly, and the camera is chosen so that columns of centres project
  // exactly onto the image borders u = −½ (inside) and u = W − ½ (outside), and depths fall on near and far.
  std::mt19937_64 rng(7);
  World world({0, 0, 0}, 0.25, {16, 16, 16});
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        const double r = unit(rng);
        world.set({x, y, z}, r < 0.07 ? Cell::occupied() : r < 0.3 ? Cell::unknown() : Cell::free());
      }
  // fx = 4 with cx = 3.5 on an 8-pixel row: u = −½ exactly where x/z = −1 and u = 7½ where x/z = +1, i.e. on
  // the diagonals through the eye, which pass through voxel centres (eye on a corner: offsets (k + ½)·0.25).
  Camera camera;
  camera.width = 8;
  camera.height = 8;
  camera.fx = camera.fy = 4.0;
  camera.cx = camera.cy = 3.5;
  camera.near = 0.375;  // the depth of the first layer of centres ahead (offset 1.5 voxels)
  camera.far = 2.375;   // a layer of centres lies exactly on it
  std::vector<Pose> poses;
  for (int k = 0; k < 24; ++k) {
    const Eigen::Vector3i corner(4 + int(unit(rng) * 8), 4 + int(unit(rng) * 8), 2 + int(unit(rng) * 4));
    const Eigen::Vector3d eye = corner.cast<double>() * 0.25;
    // The eye belongs to the voxel above its corner (floor): keep that voxel free so the pose can see.
    world.set(corner, Cell::free());
    Pose pose = Pose::Identity();  // looking along +z, image x along +x, image y along +y
    // Every other pose looks along +y (image y along −z): an exact permutation matrix, not a rounded rotation.
    if (k % 2) pose.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    pose.translation() = eye;
    poses.push_back(pose);
  }
  const auto [visible, hidden] = expect_oracle_counts(world, camera, poses, RangeWeighting::none, "corner eyes");
  EXPECT_GT(visible, 50u);
  EXPECT_GT(hidden, 50u);
  // The same eyes a few lattice steps off their corners (still exact on the lattice), where the occlusion bounds
  // are in use (an eye on a voxel boundary disables them) next to the image borders.
  std::vector<Pose> shifted = poses;
  for (Pose& pose : shifted) pose.translation() += Eigen::Vector3d(1.0, 2.0, 3.0) * (0.25 / 1024.0);
  expect_oracle_counts(world, camera, shifted, RangeWeighting::none, "eyes off the corners");
  // Recognition limits exactly on centres' distances (sums of exact squares, so the engine's norm rounds to the
  // same double): offsets (½, ½, 1½) and (1½, 1½, 1½) voxels.
  camera.min_range = std::sqrt(0.125 * 0.125 * 2 + 0.375 * 0.375);
  camera.max_range = std::sqrt(0.375 * 0.375 * 3);
  expect_oracle_counts(world, camera, poses, RangeWeighting::gaussian, "corner eyes, range limits");
}

TEST_P(VolumetricOracle, UniformBricksCrossedInOneJumpKeepTheTieRule) {
  // Bricks (8³) in a checkerboard: uniform free or unknown ones, which the walk crosses in one jump, between
  // ragged ones. Eyes on voxel corners (exact at 0.25 m) send segments out of uniform bricks exactly through their
  // edges and corners, next to the solid voxels of the ragged bricks.
  std::mt19937_64 rng(11);
  World world({0, 0, 0}, 0.25, {24, 24, 16});
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) {
        if ((x / 8 + y / 8 + z / 8) % 2 == 0) {
          if (z >= 8) world.set({x, y, z}, Cell::unknown());
          continue;
        }
        const double r = unit(rng);
        world.set({x, y, z}, r < 0.15 ? Cell::occupied() : r < 0.35 ? Cell::unknown() : Cell::free());
      }
  Camera camera = centred_camera(24, 24, 12.0);
  camera.near = 0.05;
  std::vector<Pose> poses;
  for (int k = 0; k < 16; ++k) {
    // A corner inside one of the uniform free bricks of the lowest layer (bricks (0,0), (2,0), (1,1), (0,2), (2,2)).
    const int brick = int(unit(rng) * 5);
    const Eigen::Vector2i b = brick == 0   ? Eigen::Vector2i(0, 0)
                              : brick == 1 ? Eigen::Vector2i(2, 0)
                              : brick == 2 ? Eigen::Vector2i(1, 1)
                              : brick == 3 ? Eigen::Vector2i(0, 2)
                                           : Eigen::Vector2i(2, 2);
    const Eigen::Vector3i corner(b.x() * 8 + 1 + int(unit(rng) * 7), b.y() * 8 + 1 + int(unit(rng) * 7),
                                 1 + int(unit(rng) * 7));
    Pose pose = Pose::Identity();
    if (k % 2) pose.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // along +y instead of +z, exactly
    pose.translation() = corner.cast<double>() * 0.25;
    poses.push_back(pose);
  }
  const auto [visible, hidden] = expect_oracle_counts(world, camera, poses, RangeWeighting::none, "checkerboard");
  EXPECT_GT(visible, 50u);
  EXPECT_GT(hidden, 50u);
  // Off the corners by a few lattice steps, with the occlusion bounds in use (whole bricks settled at once).
  std::vector<Pose> shifted = poses;
  for (Pose& pose : shifted) pose.translation() += Eigen::Vector3d(3.0, 1.0, 2.0) * (0.25 / 1024.0);
  expect_oracle_counts(world, camera, shifted, RangeWeighting::none, "checkerboard, eyes off the corners");
}

TEST_P(VolumetricOracle, AFloorSeenAtGrazingAnglesThroughWidePixels) {
  // A floor whose depth across one tile spans a metre (grazing_floor_world): unknown voxels standing on it are in
  // front of the floor along their own segments (visible) though deeper than the floor's nearest point in their
  // tile; the unknown layer under the floor is hidden.
  const auto [visible, hidden] = expect_oracle_counts(grazing_floor_world(), grazing_camera(), grazing_floor_poses(),
                                                      RangeWeighting::none, "grazing floor");
  EXPECT_GT(visible, 50u);
  EXPECT_GT(hidden, 50u);
}

TEST_P(VolumetricOracle, ASegmentSlipsThroughACheckerboardSlabAtAnEdge) {
  // A slab of two voxel layers (x = 3 and 4) in a checkerboard: solid at x = 3 where y + z is even, at x = 4 where
  // it is odd, so every face on the plane x = 4 hides, with the solid on alternating sides. Unknown space behind.
  // The segment from E = (3.25, y0 − 0.75, k + 0.25) (voxel units) to the centre of (6, y0 + 2, k), y0 + k even,
  // crosses x = 4 exactly on the edge y = y0 between two of those faces, passing from the free voxel (3, y0 − 1, k)
  // into the free voxel (4, y0, k): it touches the solid voxels on either side only along the edge, so the
  // candidate is visible, though every ray near it is blocked by the slab.
  World world({0, 0, 0}, 0.1, {12, 16, 8});
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 16; ++y) {
      world.set({3, y, z}, (y + z) % 2 == 0 ? Cell::occupied() : Cell::free());
      world.set({4, y, z}, (y + z) % 2 == 1 ? Cell::occupied() : Cell::free());
    }
  world.fill({5, 0, 0}, {12, 16, 8}, Cell::unknown());
  Camera camera = centred_camera(16, 16, 3.0);
  camera.near = 0.01;
  std::vector<Pose> poses;
  for (const auto& [y0, k] : {std::pair{6, 4}, std::pair{8, 2}, std::pair{7, 3}, std::pair{9, 5}}) {
    Pose pose = Pose::Identity();
    pose.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // camera z along +x, camera x along +y, camera y along +z
    pose.translation() = Eigen::Vector3d(3.25, y0 - 0.75, k + 0.25) * 0.1;
    poses.push_back(pose);
  }
  const auto [visible, hidden] = expect_oracle_counts(world, camera, poses, RangeWeighting::none, "checkerboard slab");
  EXPECT_GT(hidden, 50u);
  // The constructed segments themselves: visible by the oracle and seen through the slab by the backend.
  const std::vector<Eigen::Vector3i> solids = solid_voxels(world);
  const auto counts = make_evaluator(GetParam(), world, {.threads = 2})->evaluate(camera, poses, {});
  int k = 0;
  for (const auto& [y0, z0] : {std::pair{6, 4}, std::pair{8, 2}, std::pair{7, 3}, std::pair{9, 5}}) {
    std::int64_t e[3];
    oracle_eye(world, poses[std::size_t(k)].translation(), e);
    EXPECT_TRUE(oracle_visible(e, solids, {6, y0 + 2, z0})) << k;
    // Unknown voxels beyond the slab are seen only through its edges: this view counts some.
    EXPECT_GT(counts[std::size_t(k)].unknown_voxels, 0u) << k;
    ++k;
  }
}

TEST_P(VolumetricOracle, AWeightedWallSeesItsOwnFrontLayerOnly) {
  // wall_on_brick_boundary, weighted on its front layer and on the unknown layer behind it: the front layer's
  // voxels are visible (a solid voxel does not hide itself), though every ray to them crosses the wall's face half
  // a voxel in front of their centres; what lies behind is hidden.
  World world = wall_on_brick_boundary();
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 16; ++y) {
      world.set_weight({8, y, z}, 0.5f);
      world.set_weight({10, y, z}, 0.25f);
    }
  const Camera camera = wall_camera();
  const std::vector<Pose> poses = wall_poses();
  auto backend = make_evaluator(GetParam(), world, {.threads = 2});
  const auto counts = backend->evaluate(camera, poses, {.volumetric = true});
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const OracleCounts expected = oracle(world, camera, poses[p], RangeWeighting::none);
    EXPECT_GT(expected.weighted_sum, 5.0) << p;                  // some front-layer voxels in view
    EXPECT_EQ(std::fmod(expected.weighted_sum, 0.5), 0.0) << p;  // and nothing of the layer behind
    EXPECT_NEAR(counts[p].weighted_sum, expected.weighted_sum, 1e-9) << p;
    EXPECT_EQ(counts[p].unknown_voxels, 0u) << p;
  }
}

TEST_P(VolumetricOracle, MarginalCountsLeaveOutWhatEarlierViewsSaw) {
  // A noisy world with a weight layer on a third of the voxels; four views are taken, and every other pose is
  // scored by what it adds to them. The oracle's marginal: its own counts with the voxels its own counts of the
  // four views counted left out.
  std::mt19937_64 rng(20261224);
  Camera camera = centred_camera(40, 30, 30.0);
  camera.near = 0.05;
  World world = noisy_world(rng, {26, 22, 14}, 0.1, 0.05);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int z = 0; z < 14; ++z)
    for (int y = 0; y < 22; ++y)
      for (int x = (y + z) % 3; x < 26; x += 3) world.set_weight({x, y, z}, float(unit(rng)));
  // The taken views are the four of fourteen random poses that see most by the oracle (random poses in a noisy
  // world often see little, and the draws differ between compilers' floating point).
  const std::vector<Pose> poses = random_free_poses(world, 14, rng);
  std::vector<std::pair<std::size_t, std::size_t>> sees;  // (voxels the oracle counts, pose)
  for (std::size_t p = 0; p < poses.size(); ++p) {
    std::set<std::int64_t> counted;
    if (classify_pose(world, poses[p]) == PoseStatus::ok)
      oracle(world, camera, poses[p], RangeWeighting::none, nullptr, &counted);
    sees.push_back({counted.size(), p});
  }
  std::sort(sees.begin(), sees.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  std::vector<Pose> taken, scored;
  for (std::size_t k = 0; k < sees.size(); ++k) (k < 4 ? taken : scored).push_back(poses[sees[k].second]);
  auto backend = make_evaluator(GetParam(), world, {.threads = 2});

  SeenVoxels seen(world);
  add_seen(seen, *backend, camera, taken);
  std::set<std::int64_t> oracle_seen;
  for (const Pose& pose : taken) oracle(world, camera, pose, RangeWeighting::none, nullptr, &oracle_seen);
  ASSERT_GT(oracle_seen.size(), 100u);
  EXPECT_EQ(seen.size(), oracle_seen.size());
  for (const std::int64_t v : oracle_seen) {
    const Eigen::Vector3i voxel(int(v % 26), int(v / 26 % 22), int(v / (26 * 22)));
    EXPECT_TRUE(seen.contains(voxel)) << "voxel " << v << " seen by the oracle's views";
  }

  const auto counts = backend->evaluate(camera, scored, {.volumetric = true, .seen = &seen});
  const auto full = backend->evaluate(camera, scored, {.volumetric = true});
  std::uint64_t left_out = 0;
  for (std::size_t p = 0; p < scored.size(); ++p) {
    if (counts[p].status != PoseStatus::ok) continue;
    const OracleCounts expected = oracle(world, camera, scored[p], RangeWeighting::none, &oracle_seen);
    EXPECT_EQ(counts[p].unknown_voxels, expected.unknown_voxels) << "pose " << p;
    EXPECT_NEAR(counts[p].weighted_sum, expected.weighted_sum, 1e-9 * std::max(1.0, expected.weighted_sum)) << "pose " << p;
    left_out += full[p].unknown_voxels - counts[p].unknown_voxels;
  }
  EXPECT_GT(left_out, 20u);  // the views overlap: the case tests something
}

TEST_P(VolumetricOracle, GreedyViewsAgainstTheOracleAndExhaustiveSearch) {
  // Eight candidate views of a noisy world, three to pick by the unknown voxels they add. The oracle's own greedy
  // (from its per-view sets) must pick the same views with the same gains, and the best of all 56 triples may
  // cover at most 1/(1 − 1/e) times what the greedy three cover (the greedy bound).
  std::mt19937_64 rng(20261225);
  Camera camera = centred_camera(40, 30, 30.0);
  camera.near = 0.05;
  const World world = noisy_world(rng, {22, 18, 12}, 0.1, 0.06);
  const std::vector<Pose> candidates = random_free_poses(world, 8, rng);
  auto backend = make_evaluator(GetParam(), world, {.threads = 2});
  const std::vector<GreedyPick> picks = greedy_views(*backend, world, camera, candidates, 3, GreedyGain::unknown_voxels);

  std::vector<std::set<std::int64_t>> sees(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (classify_pose(world, candidates[c]) != PoseStatus::ok) continue;
    oracle(world, camera, candidates[c], RangeWeighting::none, nullptr, &sees[c]);
  }
  const auto cover = [&](std::initializer_list<std::size_t> views) {
    std::set<std::int64_t> all;
    for (std::size_t v : views) all.insert(sees[v].begin(), sees[v].end());
    return all.size();
  };
  std::set<std::int64_t> covered;
  std::vector<bool> taken(candidates.size(), false);
  ASSERT_EQ(picks.size(), 3u);
  for (const GreedyPick& pick : picks) {
    std::size_t best = 0, best_gain = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (taken[c]) continue;
      std::size_t gain = 0;
      for (const std::int64_t v : sees[c]) gain += !covered.count(v);
      if (gain > best_gain) best = c, best_gain = gain;
    }
    EXPECT_EQ(pick.pose, best);
    EXPECT_EQ(pick.unknown_voxels, best_gain);
    taken[best] = true;
    covered.insert(sees[best].begin(), sees[best].end());
  }
  std::size_t exhaustive = 0;
  for (std::size_t a = 0; a < 8; ++a)
    for (std::size_t b = a + 1; b < 8; ++b)
      for (std::size_t c = b + 1; c < 8; ++c) exhaustive = std::max(exhaustive, cover({a, b, c}));
  const std::size_t greedy = covered.size();
  EXPECT_GT(greedy, 100u);
  EXPECT_GE(exhaustive, greedy);
  EXPECT_GE(double(greedy), (1 - std::exp(-1.0)) * double(exhaustive));
  EXPECT_EQ(greedy, cover({picks[0].pose, picks[1].pose, picks[2].pose}));
}

INSTANTIATE_TEST_SUITE_P(Backends, VolumetricOracle, ::testing::ValuesIn(backend_names()), backend_test_name);

}  // namespace
}  // namespace vantage
