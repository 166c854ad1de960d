// The bricked world: labels read back as written, uniform bricks stay sparse, writes are tracked per brick.
#include "engine/error.h"
#include "engine/world.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <type_traits>

namespace vantage {
namespace {

TEST(World, VoxelLookupFollowsTheGridFromTheOrigin) {
  const World world({-1.0, 2.0, 0.5}, 0.25, {8, 4, 2});
  EXPECT_EQ(world.bounds().max(), Eigen::Vector3d(1.0, 3.0, 1.0));
  EXPECT_EQ(world.voxel_at({-1.0, 2.0, 0.5}), Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(world.voxel_at({0.99, 2.99, 0.99}), Eigen::Vector3i(7, 3, 1));
  EXPECT_FALSE(world.voxel_at({1.0, 2.5, 0.7}));  // the max faces belong outside
  EXPECT_FALSE(world.voxel_at({-1.01, 2.5, 0.7}));
  EXPECT_FALSE(world.voxel_at({0.0, std::nan(""), 0.7}));
  EXPECT_EQ(world.centre({1, 2, 0}), Eigen::Vector3d(-0.625, 2.625, 0.625));
}

TEST(World, CoveringRoundsOutwardToTheResolutionGrid) {
  const World world = World::covering(Eigen::AlignedBox3d(Eigen::Vector3d(-0.12, 0.0, 0.31),
                                                          Eigen::Vector3d(0.51, 0.1, 0.49)), 0.1);
  EXPECT_TRUE(world.origin().isApprox(Eigen::Vector3d(-0.2, 0.0, 0.3)));
  EXPECT_EQ(world.dims(), Eigen::Vector3i(8, 1, 2));
}

TEST(World, RejectsNonPositiveResolutionAndEmptyDims) {
  EXPECT_THROW(World({0, 0, 0}, 0.0, {1, 1, 1}), InputError);
  EXPECT_THROW(World({0, 0, 0}, std::nan(""), {1, 1, 1}), InputError);
  EXPECT_THROW(World({0, 0, 0}, 0.1, {0, 1, 1}), InputError);
}

TEST(World, CellsReadBackAsWrittenAndOnlyMixedBricksAllocate) {
  World world({0, 0, 0}, 0.1, {20, 20, 20}, Cell::unknown());  // 3×3×3 bricks, the last ones partial
  EXPECT_EQ(world.brick_dims(), Eigen::Vector3i(3, 3, 3));
  EXPECT_EQ(world.dense_brick_count(), 0);
  world.set({9, 9, 9}, Cell::landmark(513));
  EXPECT_EQ(world.at({9, 9, 9}), Cell::landmark(513));
  EXPECT_EQ(world.at({9, 9, 10}), Cell::unknown());
  EXPECT_EQ(world.dense_brick_count(), 1);
  // A fill covering whole bricks (here all of x, y in [0, 16) × z in [0, 8)) leaves them uniform.
  world.fill({0, 0, 0}, {16, 16, 8}, Cell::free());
  EXPECT_EQ(world.dense_brick_count(), 1);
  EXPECT_EQ(world.uniform_cell(world.brick_index({1, 1, 0})), Cell::free());
  EXPECT_FALSE(world.uniform_cell(world.brick_index({1, 1, 1})));
  // The partial last brick is uniform as far as it lies inside the world.
  world.fill({16, 16, 16}, {20, 20, 20}, Cell::occupied());
  EXPECT_EQ(world.uniform_cell(world.brick_index({2, 2, 2})), Cell::occupied());
}

TEST(World, AFillOfBoxesAcrossBricksEqualsSettingTheirVoxelsOneByOne) {
  // Boxes that cut bricks at every offset, overlap each other and stick out of the world; the fill writes the
  // parts of bricks run by run, the second world voxel by voxel.
  const Eigen::Vector3i dims(21, 18, 13);
  World filled({0, 0, 0}, 0.1, dims, Cell::unknown()), set_one_by_one({0, 0, 0}, 0.1, dims, Cell::unknown());
  std::mt19937 random(19);
  std::uniform_int_distribution<int> corner(-3, 23), label(0, 3);
  for (int box = 0; box < 60; ++box) {
    Eigen::Vector3i lo, hi;
    for (int axis = 0; axis < 3; ++axis) {
      const int a = corner(random), b = corner(random);
      lo[axis] = std::min(a, b);
      hi[axis] = std::max(a, b);
    }
    const Cell cell = std::array{Cell::free(), Cell::occupied(), Cell::unknown(), Cell::landmark(7)}[label(random)];
    filled.fill(lo, hi, cell);
    for (int z = std::max(lo.z(), 0); z < std::min(hi.z(), dims.z()); ++z)
      for (int y = std::max(lo.y(), 0); y < std::min(hi.y(), dims.y()); ++y)
        for (int x = std::max(lo.x(), 0); x < std::min(hi.x(), dims.x()); ++x)
          set_one_by_one.set({x, y, z}, cell);
  }
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x)
        ASSERT_EQ(filled.at({x, y, z}), set_one_by_one.at({x, y, z})) << x << " " << y << " " << z;
}

TEST(World, LargeUniformWorldCostsABrickTableNotVoxels) {
  const World world({0, 0, 0}, 0.05, {2000, 2000, 100}, Cell::unknown());  // 400 M voxels
  EXPECT_EQ(world.voxel_count(), 400'000'000);
  EXPECT_LT(world.memory_bytes(), std::size_t(32) << 20);
}

TEST(World, ChangedBricksAreTheOnesWrittenSinceAVersion) {
  World world({0, 0, 0}, 0.1, {32, 32, 32});
  const std::uint64_t before = world.version();
  world.set({1, 1, 1}, Cell::occupied());
  world.set({1, 1, 1}, Cell::occupied());  // same again
  world.set({17, 2, 30}, Cell::unknown());
  world.set({5, 5, 5}, Cell::free());      // already free: no change
  const std::vector<std::int64_t> expected{world.brick_index({0, 0, 0}), world.brick_index({2, 0, 3})};
  EXPECT_EQ(world.changed_bricks_since(before), expected);
  EXPECT_TRUE(world.changed_bricks_since(world.version()).empty());
}

TEST(World, WeightLayerIsSparseAndRejectsNonFiniteWeights) {
  World world({0, 0, 0}, 0.1, {16, 16, 16});
  EXPECT_FALSE(world.has_weights());
  world.set_weight({3, 4, 5}, 0.75f);
  EXPECT_TRUE(world.has_weights());
  EXPECT_EQ(world.weight({3, 4, 5}), 0.75f);
  EXPECT_EQ(world.weight({3, 4, 6}), 0.0f);
  EXPECT_TRUE(world.brick_has_weights(world.brick_index({0, 0, 0})));
  EXPECT_FALSE(world.brick_has_weights(world.brick_index({1, 0, 0})));
  EXPECT_THROW(world.set_weight({0, 0, 0}, std::numeric_limits<float>::infinity()), InputError);
}

TEST(World, TextureLayerIsMadeOnlyByPlainVoxelsAndKeptApartFromCells) {
  World world({0, 0, 0}, 0.1, {20, 20, 20}, Cell::occupied());  // 3×3×3 bricks, the last ones partial
  const std::size_t bare = world.memory_bytes();
  // Noise is what every voxel reads without a layer: writing it makes none.
  world.set_texture({1, 2, 3}, Texture::noise);
  world.fill_texture({0, 0, 0}, {20, 20, 20}, Texture::noise);
  EXPECT_FALSE(world.has_texture_layer());
  EXPECT_EQ(world.texture({1, 2, 3}), Texture::noise);
  EXPECT_EQ(world.memory_bytes(), bare);

  const std::uint64_t version = world.version();
  world.set_texture({1, 2, 3}, Texture::plain);
  EXPECT_TRUE(world.has_texture_layer());
  EXPECT_EQ(world.texture({1, 2, 3}), Texture::plain);
  EXPECT_EQ(world.texture({1, 2, 4}), Texture::noise);
  // One brick's bits and the per-brick table; cells and versions are untouched (no backend reads textures).
  EXPECT_EQ(world.memory_bytes(), bare + 27 * sizeof(void*) + kBrickVoxels / 8);
  EXPECT_EQ(world.version(), version);
  EXPECT_EQ(world.at({1, 2, 3}), Cell::occupied());
  world.set({1, 2, 3}, Cell::landmark(5));
  EXPECT_EQ(world.texture({1, 2, 3}), Texture::plain);
  const std::size_t one_plain_brick = world.memory_bytes();  // and now one dense brick of cells

  // A fill across bricks, clipped to the world: partial bricks bit by bit, whole ones at once.
  world.fill_texture({6, 0, 0}, {30, 8, 8}, Texture::plain);
  int plain = 0;
  for (int z = 0; z < 20; ++z)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 20; ++x) plain += world.texture({x, y, z}) == Texture::plain;
  EXPECT_EQ(plain, 14 * 8 * 8 + 1);
  EXPECT_EQ(world.texture({19, 7, 7}), Texture::plain);
  EXPECT_EQ(world.texture({19, 8, 7}), Texture::noise);
  // Noise over whole bricks frees them again; over part of one it clears bits.
  world.fill_texture({8, 0, 0}, {20, 8, 8}, Texture::noise);
  world.fill_texture({6, 0, 0}, {7, 8, 8}, Texture::noise);
  EXPECT_EQ(world.memory_bytes(), one_plain_brick);
  EXPECT_EQ(world.texture({7, 3, 3}), Texture::plain);
  EXPECT_EQ(world.texture({6, 3, 3}), Texture::noise);
  EXPECT_EQ(world.texture({9, 3, 3}), Texture::noise);

  // World is move-only (bricks own their arrays); a move carries the layer.
  static_assert(!std::is_copy_constructible_v<World> && std::is_nothrow_move_constructible_v<World>);
  const World moved = std::move(world);
  EXPECT_EQ(moved.texture({7, 3, 3}), Texture::plain);
  EXPECT_EQ(moved.texture({1, 2, 3}), Texture::plain);
}

}  // namespace
}  // namespace vantage
