// The greedy face mesher against faces counted by hand and voxel by voxel.
#include "engine/face_mesh.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <tuple>

namespace vantage {
namespace {

constexpr double kRes = 0.05;

// One unit face: normal axis, plane index, and the voxel indices along the other two axes ((axis+1)%3, (axis+2)%3).
using UnitFace = std::tuple<int, int, int, int>;
using FaceMap = std::map<UnitFace, std::pair<Label, std::uint16_t>>;

bool heavy(Cell cell, FaceSet set) { return set == FaceSet::visible ? !cell.is_free() : cell.is_solid(); }

// The faces the mesh should cover, found by looking at every pair of neighbouring voxels inside the world.
FaceMap faces_voxel_by_voxel(const World& world, FaceSet set) {
  FaceMap faces;
  const Eigen::Vector3i d = world.dims();
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x)
        for (int axis = 0; axis < 3; ++axis) {
          const Eigen::Vector3i below(x, y, z);
          Eigen::Vector3i above = below;
          ++above[axis];
          if (!world.contains(above)) continue;
          const Cell a = world.at(below), b = world.at(above);
          if (heavy(a, set) == heavy(b, set)) continue;
          const Cell key = heavy(a, set) ? a : b;
          faces[{axis, above[axis], below[(axis + 1) % 3], below[(axis + 2) % 3]}] = {key.label, key.landmark_id};
        }
  return faces;
}

// The unit faces the quads cover; fails the test if two quads cover the same face.
FaceMap faces_of_quads(const World& world, const std::vector<FaceQuad>& quads) {
  FaceMap faces;
  for (const FaceQuad& q : quads) {
    const int u_axis = (q.axis + 1) % 3, v_axis = (q.axis + 2) % 3;
    const Eigen::Vector3d lo = (q.corners[0] - world.origin()) / world.resolution();
    const Eigen::Vector3d hi = (q.corners[2] - world.origin()) / world.resolution();
    EXPECT_NEAR(lo[q.axis], q.plane, 1e-9);
    EXPECT_NEAR(hi[q.axis], q.plane, 1e-9);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(q.corners[c][q.axis], q.corners[0][q.axis], 1e-12);
    for (int v = int(std::lround(lo[v_axis])); v < int(std::lround(hi[v_axis])); ++v)
      for (int u = int(std::lround(lo[u_axis])); u < int(std::lround(hi[u_axis])); ++u) {
        const bool inserted = faces.insert({{q.axis, q.plane, u, v}, {q.cell.label, q.cell.landmark_id}}).second;
        EXPECT_TRUE(inserted) << "two quads cover face axis " << q.axis << " plane " << q.plane << " (" << u << ", "
                              << v << ")";
      }
  }
  return faces;
}

double total_area(const std::vector<FaceQuad>& quads) {
  double area = 0;
  for (const FaceQuad& q : quads) area += q.area();
  return area;
}

TEST(FaceMesh, SingleVoxelGivesSixUnitQuads) {
  World world(Eigen::Vector3d(-1, 2, 0.5), kRes, {20, 20, 20});
  world.set({7, 9, 11}, Cell::occupied());
  for (FaceSet set : {FaceSet::visible, FaceSet::occluders}) {
    const auto quads = mesh_world(world, set);
    ASSERT_EQ(quads.size(), 6u);
    int per_axis[3] = {0, 0, 0};
    for (const FaceQuad& q : quads) {
      EXPECT_NEAR(q.area(), kRes * kRes, 1e-12);
      EXPECT_EQ(q.cell, Cell::occupied());
      ++per_axis[q.axis];
      // The voxel spans [origin + 7·res, origin + 8·res] along x and so on.
      const double expected_lo = world.origin()[q.axis] + Eigen::Vector3d(7, 9, 11)[q.axis] * kRes;
      const double coordinate = q.corners[0][q.axis];
      EXPECT_TRUE(std::abs(coordinate - expected_lo) < 1e-12 || std::abs(coordinate - expected_lo - kRes) < 1e-12)
          << "axis " << q.axis << " at " << coordinate;
    }
    for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(per_axis[axis], 2);
  }
}

TEST(FaceMesh, SolidBoxGivesSixMergedRectangles) {
  World world(Eigen::Vector3d::Zero(), kRes, {16, 16, 16});
  world.fill({5, 6, 7}, {7, 9, 11}, Cell::occupied());  // 2 × 3 × 4 voxels, across brick borders
  const auto quads = mesh_world(world, FaceSet::visible);
  ASSERT_EQ(quads.size(), 6u);
  EXPECT_NEAR(total_area(quads), 2.0 * (2 * 3 + 3 * 4 + 2 * 4) * kRes * kRes, 1e-12);
}

TEST(FaceMesh, BoxesOfDifferentLandmarksAreNotMerged) {
  World world(Eigen::Vector3d::Zero(), kRes, {16, 16, 16});
  world.fill({2, 2, 2}, {4, 4, 4}, Cell::landmark(1));
  world.fill({4, 2, 2}, {6, 4, 4}, Cell::landmark(2));
  const auto quads = mesh_world(world, FaceSet::visible);
  // Each 2×2×2 cube shows five 2×2 faces; the face they share is between two non-free voxels.
  ASSERT_EQ(quads.size(), 10u);
  for (const FaceQuad& q : quads) {
    EXPECT_NEAR(q.area(), 4 * kRes * kRes, 1e-12);
    const double x_mid = 0.25 * (q.corners[0].x() + q.corners[1].x() + q.corners[2].x() + q.corners[3].x());
    EXPECT_EQ(q.cell, Cell::landmark(x_mid < 4 * kRes ? 1 : 2)) << "quad centred at x = " << x_mid;
  }
}

TEST(FaceMesh, WallAcrossTheWorldGivesItsTwoFaces) {
  World world(Eigen::Vector3d(0.3, -0.2, 0.0), kRes, {40, 10, 12});  // two chunks along x
  world.fill({25, 0, 0}, {27, 10, 12}, Cell::occupied());
  const auto quads = mesh_world(world, FaceSet::visible);
  ASSERT_EQ(quads.size(), 2u);
  for (const FaceQuad& q : quads) {
    EXPECT_EQ(q.axis, 0);
    EXPECT_TRUE(q.plane == 25 || q.plane == 27);
    EXPECT_NEAR(q.area(), 10 * 12 * kRes * kRes, 1e-12);
  }
}

TEST(FaceMesh, UnknownHidesNothingInTheOccluderSet) {
  World world(Eigen::Vector3d::Zero(), kRes, {12, 12, 12});
  world.set({5, 5, 5}, Cell::occupied());
  world.set({6, 5, 5}, Cell::unknown());
  // Seen: a 2×1×1 non-free bar; its long sides split because the two halves differ → 2 + 4·2 unit quads.
  EXPECT_EQ(mesh_world(world, FaceSet::visible).size(), 10u);
  // Hiding: only the occupied voxel, including its face towards the unknown voxel.
  const auto occluders = mesh_world(world, FaceSet::occluders);
  EXPECT_EQ(occluders.size(), 6u);
  for (const FaceQuad& q : occluders) EXPECT_EQ(q.cell, Cell::occupied());
}

// A world spanning several chunks, uniform in places and mixed elsewhere, with odd dims so bricks stick out.
World random_world(unsigned seed) {
  World world(Eigen::Vector3d(-1.0, 0.5, 0.0), kRes, {70, 41, 37});
  std::mt19937 rng(seed);
  world.fill({0, 0, 0}, {70, 41, 3}, Cell::occupied());
  world.fill({40, 0, 20}, {70, 41, 37}, Cell::unknown());
  std::uniform_int_distribution<int> label(0, 9);
  for (int z = 3; z < 37; ++z)
    for (int y = 0; y < 41; ++y)
      for (int x = 0; x < 40; ++x) {
        const int r = label(rng);
        if (r < 6) continue;
        world.set({x, y, z}, r == 6 ? Cell::occupied() : r == 7 ? Cell::unknown() : Cell::landmark(std::uint16_t(r)));
      }
  world.fill({10, 10, 10}, {30, 30, 16}, Cell::landmark(3));
  return world;
}

TEST(FaceMesh, QuadsCoverExactlyTheExposedFaces) {
  const World world = random_world(7);
  for (FaceSet set : {FaceSet::visible, FaceSet::occluders}) {
    const auto quads = mesh_world(world, set);
    const FaceMap expected = faces_voxel_by_voxel(world, set);
    EXPECT_EQ(faces_of_quads(world, quads), expected);
    EXPECT_NEAR(total_area(quads), double(expected.size()) * kRes * kRes, 1e-9);
    EXPECT_LT(quads.size(), expected.size());  // merging happened
  }
}

std::vector<FaceQuad> sorted(std::vector<FaceQuad> quads) {
  auto key = [](const FaceQuad& q) {
    return std::make_tuple(q.axis, q.plane, q.corners[0].x(), q.corners[0].y(), q.corners[0].z(),
                           q.corners[2].x(), q.corners[2].y(), q.corners[2].z(), int(q.cell.label),
                           q.cell.landmark_id);
  };
  std::sort(quads.begin(), quads.end(), [&](const FaceQuad& a, const FaceQuad& b) { return key(a) < key(b); });
  return quads;
}

void expect_same_quads(const std::vector<FaceQuad>& a, const std::vector<FaceQuad>& b) {
  const auto sa = sorted(a), sb = sorted(b);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(sa[i].axis, sb[i].axis);
    EXPECT_EQ(sa[i].plane, sb[i].plane);
    EXPECT_EQ(sa[i].cell, sb[i].cell);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(sa[i].corners[c], sb[i].corners[c]);
  }
}

TEST(FaceMesh, UpdateRemeshesOnlyTheTouchedChunks) {
  World world = random_world(11);  // 3 × 2 × 2 chunks
  FaceMesh mesh(FaceSet::visible);
  EXPECT_EQ(mesh.update(world).size(), std::size_t(chunk_count(world)));
  EXPECT_TRUE(mesh.update(world).empty());

  // Inside chunk (1, 0, 0), away from its upper borders.
  world.set({40, 5, 5}, Cell::landmark(9));
  EXPECT_EQ(mesh.update(world), std::vector<std::int64_t>{chunk_index(world, {1, 0, 0})});
  expect_same_quads(mesh.all_quads(), mesh_world(world, FaceSet::visible));

  // Voxel x = 31 lies in the top brick layer of chunk 0 along x; chunk (1, 0, 0) owns the plane x = 32 beside it.
  world.set({31, 20, 20}, Cell::free());
  world.set({31, 20, 21}, Cell::occupied());
  EXPECT_EQ(mesh.update(world),
            (std::vector<std::int64_t>{chunk_index(world, {0, 0, 0}), chunk_index(world, {1, 0, 0})}));
  expect_same_quads(mesh.all_quads(), mesh_world(world, FaceSet::visible));

  // A brick at the corner of a chunk touches the chunks above it along all three axes.
  world.set({63, 31, 31}, Cell::occupied());
  const std::vector<std::int64_t> expected = {chunk_index(world, {1, 0, 0}), chunk_index(world, {2, 0, 0}),
                                              chunk_index(world, {1, 1, 0}), chunk_index(world, {1, 0, 1})};
  std::vector<std::int64_t> sorted_expected = expected;
  std::sort(sorted_expected.begin(), sorted_expected.end());
  EXPECT_EQ(mesh.update(world), sorted_expected);
  expect_same_quads(mesh.all_quads(), mesh_world(world, FaceSet::visible));
}

TEST(FaceMesh, LargeMostlyUniformWorldMeshesQuickly) {
  // 100 × 100 × 5 m at 5 cm: a 20 cm floor slab and one 50 cm cube floating above it.
  World world(Eigen::Vector3d::Zero(), kRes, {2000, 2000, 100});
  world.fill({0, 0, 0}, {2000, 2000, 4}, Cell::occupied());
  world.fill({1003, 998, 40}, {1013, 1008, 50}, Cell::landmark(5));
  const auto start = std::chrono::steady_clock::now();
  FaceMesh mesh(FaceSet::visible);
  mesh.update(world);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("meshed %lld chunks, %zu quads in %.2f s\n", (long long)chunk_count(world), mesh.quad_count(), seconds);
  // The floor's top (its bottom is an outer face) is cut into one rectangle per chunk column: ⌈2000/32⌉² of them.
  const std::vector<FaceQuad> quads = mesh.all_quads();
  EXPECT_EQ(quads.size(), 63u * 63u + 6u);
  EXPECT_NEAR(total_area(quads), 100.0 * 100.0 + 6 * 0.5 * 0.5, 1e-6);
}

}  // namespace
}  // namespace vantage
