// Scene files: every expected voxel set is derived in the test itself (hand counts, an independent per-voxel
// inside test of the same geometry, or a mesh the test writes in four formats compared against the primitive).
#include "engine/camera.h"
#include "engine/error.h"
#include "engine/scene.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace vantage {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using Eigen::Vector3i;

const fs::path kAssets = fs::path(VANTAGE_SOURCE_DIR) / "assets";

class SceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() /
                 ("vantage_scene_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = directory_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  World load(const std::string& yaml) const { return load_scene(write("scene.yaml", yaml)); }

  fs::path directory_;
};

const std::string kUnitWorld = "resolution: 0.1\nbounds: {min: [0, 0, 0], max: [1, 1, 1]}\n";
const std::string kFineWorld = "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [1, 1, 1]}\n";

std::int64_t count_if(const World& world, const std::function<bool(const Vector3i&, Cell)>& predicate) {
  std::int64_t count = 0;
  for (int z = 0; z < world.dims().z(); ++z)
    for (int y = 0; y < world.dims().y(); ++y)
      for (int x = 0; x < world.dims().x(); ++x)
        if (predicate({x, y, z}, world.at({x, y, z}))) ++count;
  return count;
}

std::int64_t count_label(const World& world, Label label) {
  return count_if(world, [&](const Vector3i&, Cell cell) { return cell.label == label; });
}

// Every voxel holds expected(centre).
void expect_cells(const World& world, const std::function<Cell(const Vector3d&)>& expected) {
  std::int64_t wrong = 0;
  for (int z = 0; z < world.dims().z(); ++z)
    for (int y = 0; y < world.dims().y(); ++y)
      for (int x = 0; x < world.dims().x(); ++x) {
        const Vector3i voxel(x, y, z);
        const Cell want = expected(world.centre(voxel));
        if (world.at(voxel) != want && wrong++ == 0)
          ADD_FAILURE() << "first wrong voxel (" << x << ", " << y << ", " << z << "): is "
                        << to_string(world.at(voxel).label) << ", expected " << to_string(want.label);
      }
  EXPECT_EQ(wrong, 0);
}

// Every voxel is `inside_cell` exactly where `inside(centre)` holds and `outside_cell` elsewhere.
void expect_voxels(const World& world, const std::function<bool(const Vector3d&)>& inside, Cell inside_cell,
                   Cell outside_cell = Cell::free()) {
  expect_cells(world, [&](const Vector3d& centre) { return inside(centre) ? inside_cell : outside_cell; });
}

void expect_same_world(const World& a, const World& b) {
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_TRUE(a.origin().isApprox(b.origin()));
  expect_voxels(
      a, [&](const Vector3d& centre) { return b.at(*b.voxel_at(centre)).label != Label::free; }, Cell::occupied());
}

Eigen::Matrix3d rotation_rpy_deg(double roll, double pitch, double yaw) {
  const double d = std::numbers::pi / 180;
  return (Eigen::AngleAxisd(yaw * d, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch * d, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll * d, Vector3d::UnitX()))
      .toRotationMatrix();
}

int line_containing(const std::string& text, const std::string& marker) {
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number)
    if (line.find(marker) != std::string::npos) return number;
  ADD_FAILURE() << "marker " << marker << " not in the text";
  return -1;
}

// --- primitives ---

TEST_F(SceneTest, GridAlignedBoxHasHandCountedVoxels) {
  // x in [0.2, 0.7], y in [0.2, 0.5], z in [0.2, 0.4]: 5 · 3 · 2 voxel centres at 0.1 m.
  const World world = load(kUnitWorld + "objects:\n  - box: {size: [0.5, 0.3, 0.2]}\n"
                                        "    pose: {position: [0.45, 0.35, 0.3]}\n    label: occupied\n");
  EXPECT_EQ(world.dims(), Vector3i(10, 10, 10));
  EXPECT_EQ(count_label(world, Label::occupied), 5 * 3 * 2);
  for (const Vector3i& corner : {Vector3i(2, 2, 2), Vector3i(6, 4, 3)}) EXPECT_EQ(world.at(corner), Cell::occupied());
  for (const Vector3i& outside : {Vector3i(1, 2, 2), Vector3i(7, 4, 3), Vector3i(6, 5, 3), Vector3i(6, 4, 4)})
    EXPECT_EQ(world.at(outside), Cell::free());
}

TEST_F(SceneTest, SphereMatchesAnalyticCentreCount) {
  const Vector3d centre(0.52, 0.47, 0.5);
  const double radius = 0.33;
  const World world = load(kFineWorld + "objects:\n  - sphere: {radius: 0.33}\n"
                                        "    pose: {position: [0.52, 0.47, 0.5]}\n    label: occupied\n");
  std::int64_t analytic = 0;  // grid centres (0.025 + 0.05 k) inside the ball
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 20; ++k)
        if ((Vector3d(0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.025 + 0.05 * k) - centre).squaredNorm() <= radius * radius)
          ++analytic;
  EXPECT_EQ(count_label(world, Label::occupied), analytic);
  expect_voxels(world, [&](const Vector3d& c) { return (c - centre).squaredNorm() <= radius * radius; },
                Cell::occupied());
}

TEST_F(SceneTest, RotatedCylinderMatchesPerVoxelInsideTest) {
  const Vector3d centre(0.5, 0.45, 0.55);
  const Eigen::Matrix3d rotation = rotation_rpy_deg(30, 20, 10);
  const World world = load(kFineWorld + "objects:\n  - cylinder: {radius: 0.17, height: 0.5}\n"
                                        "    pose: {position: [0.5, 0.45, 0.55], rpy_deg: [30, 20, 10]}\n"
                                        "    label: unknown\n");
  expect_voxels(
      world,
      [&](const Vector3d& c) {
        const Vector3d local = rotation.transpose() * (c - centre);
        return local.head<2>().squaredNorm() <= 0.17 * 0.17 && std::abs(local.z()) <= 0.25;
      },
      Cell::unknown());
  EXPECT_GT(count_label(world, Label::unknown), 100);
}

TEST_F(SceneTest, BoxTurnedByYaw90SwapsItsSides) {
  const World turned = load(kUnitWorld + "objects:\n  - box: {size: [0.5, 0.3, 0.2]}\n"
                                         "    pose: {position: [0.45, 0.45, 0.3], rpy_deg: [0, 0, 90]}\n"
                                         "    label: occupied\n");
  // Turned a quarter about z, the 0.5 m side lies along y: x in [0.3, 0.6], y in [0.2, 0.7].
  expect_voxels(
      turned,
      [](const Vector3d& c) { return c.x() > 0.3 && c.x() < 0.6 && c.y() > 0.2 && c.y() < 0.7 && c.z() > 0.2 && c.z() < 0.4; },
      Cell::occupied());
  EXPECT_EQ(count_label(turned, Label::occupied), 3 * 5 * 2);
}

TEST_F(SceneTest, RotatedBoxMatchesPerVoxelInsideTest) {
  const Vector3d centre(0.5, 0.5, 0.5), half(0.3, 0.12, 0.2);
  const Eigen::Matrix3d rotation = rotation_rpy_deg(10, 20, 35);
  const World world = load(kFineWorld + "objects:\n  - box: {size: [0.6, 0.24, 0.4]}\n"
                                        "    pose: {position: [0.5, 0.5, 0.5], rpy_deg: [10, 20, 35]}\n"
                                        "    label: occupied\n");
  expect_voxels(
      world,
      [&](const Vector3d& c) { return ((rotation.transpose() * (c - centre)).cwiseAbs().array() <= half.array()).all(); },
      Cell::occupied());
}

TEST_F(SceneTest, LaterObjectsOverwriteEarlierOnes) {
  // An occupied 0.6 m cube with a free 0.2 m cube carved out of its middle: 6³ − 2³ voxels.
  const World world = load(kUnitWorld + "objects:\n"
                                        "  - {box: {size: [0.6, 0.6, 0.6]}, pose: {position: [0.5, 0.5, 0.5]}, label: occupied}\n"
                                        "  - {box: {size: [0.2, 0.2, 0.2]}, pose: {position: [0.5, 0.5, 0.5]}, label: free}\n");
  EXPECT_EQ(count_label(world, Label::occupied), 6 * 6 * 6 - 2 * 2 * 2);
  EXPECT_EQ(world.at({4, 4, 4}), Cell::free());
}

TEST_F(SceneTest, ObjectTexturesArePaintedInOrderAndLandmarksKeepThem) {
  // A plain 0.6 m cube; a noise 0.2 m cube over one corner of it; a free 0.2 m cube carved out of another corner
  // and an unknown region over a third (free and unknown voxels read noise); a landmark point on a plain voxel.
  const World world = load(kUnitWorld + "objects:\n"
                                        "  - {box: {size: [0.6, 0.6, 0.6]}, pose: {position: [0.5, 0.5, 0.5]},"
                                        " label: occupied, texture: plain}\n"
                                        "  - {box: {size: [0.2, 0.2, 0.2]}, pose: {position: [0.3, 0.3, 0.3]},"
                                        " label: occupied, texture: noise}\n"
                                        "  - {box: {size: [0.2, 0.2, 0.2]}, pose: {position: [0.7, 0.7, 0.7]}, label: free}\n"
                                        "unknown_regions: [{min: [0.6, 0.2, 0.2], max: [0.8, 0.4, 0.4]}]\n"
                                        "landmarks: {points: [{position: [0.45, 0.55, 0.65], id: 9}]}\n");
  EXPECT_TRUE(world.has_texture_layer());
  const auto plain = [&](const Vector3i& voxel, Cell) { return world.texture(voxel) == Texture::plain; };
  EXPECT_EQ(count_if(world, plain), 6 * 6 * 6 - 3 * 2 * 2 * 2);
  EXPECT_EQ(world.texture({2, 2, 2}), Texture::noise);  // the noise cube
  EXPECT_EQ(world.texture({7, 7, 7}), Texture::noise);  // carved
  EXPECT_EQ(world.texture({7, 3, 3}), Texture::noise);  // unknown
  EXPECT_EQ(world.at({4, 5, 6}), Cell::landmark(9));
  EXPECT_EQ(world.texture({4, 5, 6}), Texture::plain);
  // Without a texture key every object is noise, and no layer is made.
  const World noise = load(kUnitWorld + "objects:\n  - {box: {size: [0.6, 0.6, 0.6]}, pose: {position: [0.5, 0.5, 0.5]},"
                                        " label: landmark, id: 3}\n");
  EXPECT_FALSE(noise.has_texture_layer());
}

TEST_F(SceneTest, LandmarkObjectCarriesItsId) {
  const World world = load(kUnitWorld + "objects:\n  - {name: target, box: {size: [0.2, 0.2, 0.2]},"
                                        " pose: {position: [0.3, 0.3, 0.3]}, label: landmark, id: 4242}\n");
  EXPECT_EQ(count_if(world, [](const Vector3i&, Cell cell) { return cell == Cell::landmark(4242); }), 8);
  EXPECT_EQ(count_if(world, [](const Vector3i&, Cell cell) { return !cell.is_free(); }), 8);
}

TEST_F(SceneTest, UnknownRegionsAndDefaultLabel) {
  const World regions = load(kUnitWorld + "objects:\n"
                                          "  - {box: {size: [1, 1, 0.2]}, pose: {position: [0.5, 0.5, 0.1]}, label: occupied}\n"
                                          "unknown_regions:\n  - {min: [0.2, 0.2, 0], max: [0.6, 0.6, 0.4]}\n");
  // The region (4 · 4 · 4 voxels) overwrites the floor slab (10 · 10 · 2) where they overlap (4 · 4 · 2).
  EXPECT_EQ(count_label(regions, Label::unknown), 64);
  EXPECT_EQ(count_label(regions, Label::occupied), 200 - 32);
  expect_cells(regions, [](const Vector3d& c) {
    const bool in_region = c.x() > 0.2 && c.x() < 0.6 && c.y() > 0.2 && c.y() < 0.6 && c.z() < 0.4;
    if (in_region) return Cell::unknown();
    return c.z() < 0.2 ? Cell::occupied() : Cell::free();
  });

  const World unknown = load(kUnitWorld + "default: unknown\n");
  EXPECT_EQ(count_label(unknown, Label::unknown), 1000);
  EXPECT_EQ(unknown.dense_brick_count(), 0);
}

// --- meshes ---

// The unit cube [-0.5, 0.5]³ as 8 vertices and 12 outward triangles.
const std::vector<Vector3d> kCubeVertices = {{-0.5, -0.5, -0.5}, {0.5, -0.5, -0.5}, {0.5, 0.5, -0.5}, {-0.5, 0.5, -0.5},
                                             {-0.5, -0.5, 0.5},  {0.5, -0.5, 0.5},  {0.5, 0.5, 0.5},  {-0.5, 0.5, 0.5}};
const std::vector<std::array<int, 3>> kCubeTriangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

std::string cube_obj() {
  std::ostringstream out;
  for (const Vector3d& v : kCubeVertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : kCubeTriangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return out.str();
}

std::string cube_ply() {
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vector3d& v : kCubeVertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : kCubeTriangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  return out.str();
}

std::string cube_stl() {
  std::ostringstream out;
  out << "solid cube\n";
  for (const auto& t : kCubeTriangles) {
    const Vector3d n =
        (kCubeVertices[t[1]] - kCubeVertices[t[0]]).cross(kCubeVertices[t[2]] - kCubeVertices[t[0]]).normalized();
    out << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int i : t) out << "   vertex " << kCubeVertices[i].x() << " " << kCubeVertices[i].y() << " " << kCubeVertices[i].z() << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid cube\n";
  return out.str();
}

// glTF 2.0 with the geometry in a side file cube.bin (float positions, then uint16 indices).
std::string cube_gltf(const std::function<std::string(const std::string&, const std::string&)>& write) {
  std::string bin;
  for (const Vector3d& v : kCubeVertices)
    for (int axis = 0; axis < 3; ++axis) {
      const float value = float(v[axis]);
      bin.append(reinterpret_cast<const char*>(&value), sizeof value);
    }
  for (const auto& t : kCubeTriangles)
    for (int i : t) {
      const std::uint16_t index = std::uint16_t(i);
      bin.append(reinterpret_cast<const char*>(&index), sizeof index);
    }
  write("cube.bin", bin);
  const nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 4}}}}}}},
      {"buffers", {{{"uri", "cube.bin"}, {"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 96}, {"target", 34962}},
        {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 72}, {"target", 34963}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 8}, {"type", "VEC3"},
         {"min", {-0.5, -0.5, -0.5}}, {"max", {0.5, 0.5, 0.5}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}}}};
  return gltf.dump(2);
}

TEST_F(SceneTest, CubeMeshInEveryFormatEqualsTheBoxPrimitive) {
  const auto writer = [this](const std::string& name, const std::string& text) { return write(name, text); };
  const std::map<std::string, std::string> files = {{"cube.obj", cube_obj()},
                                                    {"cube.ply", cube_ply()},
                                                    {"cube.stl", cube_stl()},
                                                    {"cube.gltf", cube_gltf(writer)}};
  for (const auto& [name, text] : files) write(name, text);
  // Grid-aligned, turned, and sticking out of the world through two faces (both clipped alike).
  for (const std::string pose : {"pose: {position: [0.45, 0.55, 0.35]}",
                                 "pose: {position: [0.45, 0.55, 0.35], rpy_deg: [15, 0, 30]}",
                                 "pose: {position: [0.95, 0.5, 0.05], rpy_deg: [0, 0, 10]}"}) {
    const World box = load(kFineWorld + "objects:\n  - {box: {size: [0.3, 0.3, 0.3]}, " + pose + ", label: occupied}\n");
    EXPECT_GT(count_label(box, Label::occupied), 50);
    for (const auto& [name, text] : files) {
      SCOPED_TRACE(name + " " + pose);
      const World mesh = load(kFineWorld + "objects:\n  - {mesh: {file: " + name + ", scale: 0.3}, " + pose +
                              ", label: occupied}\n");
      expect_same_world(mesh, box);
    }
  }
  const World aligned = load(kFineWorld + "objects:\n  - {box: {size: [0.3, 0.3, 0.3]}, pose: {position: [0.45, 0.55, 0.35]}, label: occupied}\n");
  EXPECT_EQ(count_label(aligned, Label::occupied), 6 * 6 * 6);  // 0.3 m at 5 cm
}

TEST_F(SceneTest, GltfNodeTransformMovesTheMesh) {
  const auto writer = [this](const std::string& name, const std::string& text) { return write(name, text); };
  nlohmann::json gltf = nlohmann::json::parse(cube_gltf(writer));
  gltf["nodes"][0]["translation"] = {0.5, 0.0, 0.0};  // in the mesh's own units, before the scene's scale
  write("moved.gltf", gltf.dump());
  const World mesh = load(kFineWorld + "objects:\n  - {mesh: {file: moved.gltf, scale: 0.3}, pose: {position: [0.3, 0.5, 0.5]}, label: occupied}\n");
  const World box = load(kFineWorld + "objects:\n  - {box: {size: [0.3, 0.3, 0.3]}, pose: {position: [0.45, 0.5, 0.5]}, label: occupied}\n");
  expect_same_world(mesh, box);
}

TEST_F(SceneTest, ShippedWedgePlyMatchesItsInequalities) {
  const std::string file = (kAssets / "meshes" / "wedge.ply").string();
  const World world = load(kFineWorld + "objects:\n  - {mesh: {file: " + file + "}, pose: {position: [0.1, 0.2, 0.3]}, label: occupied}\n");
  const Vector3d origin(0.1, 0.2, 0.3);
  expect_voxels(
      world,
      [&](const Vector3d& c) {
        const Vector3d p = c - origin;
        return p.x() >= 0 && p.z() >= 0 && p.y() >= 0 && p.y() <= 0.2 && p.x() / 0.4 + p.z() / 0.3 <= 1;
      },
      Cell::occupied());
  EXPECT_GT(count_label(world, Label::occupied), 0);
}

TEST_F(SceneTest, ShippedPyramidStlMatchesItsInequalities) {
  const std::string file = (kAssets / "meshes" / "pyramid.stl").string();
  const World world = load(kFineWorld + "objects:\n  - {mesh: {file: " + file + "}, pose: {position: [0.3, 0.2, 0.1]}, label: occupied}\n");
  const Vector3d origin(0.3, 0.2, 0.1);
  expect_voxels(
      world,
      [&](const Vector3d& c) {
        const Vector3d p = c - origin;
        return p.z() >= 0 && p.z() <= 1.5 * std::min({p.x(), p.y(), 0.4 - p.x(), 0.4 - p.y()});
      },
      Cell::occupied());
  EXPECT_GT(count_label(world, Label::occupied), 0);
}

// --- landmarks ---

TEST_F(SceneTest, LandmarkPointsMarkTheVoxelContainingThem) {
  const World world = load(kUnitWorld + "objects:\n  - {box: {size: [1, 1, 0.2]}, pose: {position: [0.5, 0.5, 0.1]}, label: occupied}\n"
                                        "landmarks:\n  points:\n    - {position: [0.33, 0.71, 0.12], id: 3}\n"
                                        "    - {position: [0.05, 0.05, 0.05], id: 65535}\n");
  EXPECT_EQ(world.at({3, 7, 1}), Cell::landmark(3));
  EXPECT_EQ(world.at({0, 0, 0}), Cell::landmark(65535));
  EXPECT_EQ(count_label(world, Label::landmark), 2);
  EXPECT_EQ(count_label(world, Label::occupied), 198);
}

const std::string kRandomBase =
    kUnitWorld + "objects:\n"
                 "  - {box: {size: [1, 1, 0.2]}, pose: {position: [0.5, 0.5, 0.1]}, label: occupied}\n"
                 "  - {box: {size: [0.2, 0.2, 0.6]}, pose: {position: [0.5, 0.5, 0.5]}, label: occupied}\n";

TEST_F(SceneTest, RandomLandmarksAreDistinctExposedAndRepeatable) {
  const World plain = load(kRandomBase);
  const auto exposed = [&](const Vector3i& v) {
    if (plain.at(v).label != Label::occupied) return false;
    for (const Vector3i& step : {Vector3i(1, 0, 0), Vector3i(-1, 0, 0), Vector3i(0, 1, 0), Vector3i(0, -1, 0),
                                Vector3i(0, 0, 1), Vector3i(0, 0, -1)})
      if (plain.contains(v + step) && plain.at(v + step).is_free()) return true;
    return false;
  };
  const auto landmarks = [&](const std::string& random) {
    const World world = load(kRandomBase + "landmarks:\n  random: " + random + "\n");
    std::map<std::uint16_t, std::vector<Vector3i>> by_id;
    count_if(world, [&](const Vector3i& v, Cell cell) {
      if (cell.label == Label::landmark) by_id[cell.landmark_id].push_back(v);
      else EXPECT_EQ(cell, plain.at(v));  // nothing else changed
      return false;
    });
    return by_id;
  };
  const auto first = landmarks("{count: 20, seed: 1, first_id: 100}");
  ASSERT_EQ(first.size(), 20u);
  std::uint16_t expected_id = 100;
  for (const auto& [id, voxels] : first) {
    EXPECT_EQ(id, expected_id++);
    ASSERT_EQ(voxels.size(), 1u);  // distinct voxels, one per id
    EXPECT_TRUE(exposed(voxels[0])) << voxels[0].transpose();
  }
  EXPECT_EQ(landmarks("{count: 20, seed: 1, first_id: 100}"), first);
  EXPECT_NE(landmarks("{count: 20, seed: 2, first_id: 100}"), first);

  // Restricted to the post (z > 0.2), every landmark lies on it.
  for (const auto& [id, voxels] : landmarks("{count: 10, seed: 5, first_id: 1, within: {min: [0, 0, 0.2], max: [1, 1, 1]}}"))
    EXPECT_GT(plain.centre(voxels[0]).z(), 0.2) << id;

  // Every exposed voxel whose centre lies in a region (faces on voxel centres and between them) can be asked for,
  // and not one more: the reader looks only near the region, and must not lose its edges.
  const Eigen::AlignedBox3d region(Eigen::Vector3d(0.25, 0.15, 0.05), Eigen::Vector3d(0.72, 0.85, 0.45));
  const std::int64_t in_region =
      count_if(plain, [&](const Vector3i& v, Cell) { return exposed(v) && region.contains(plain.centre(v)); });
  ASSERT_GT(in_region, 20);
  const std::string within = ", within: {min: [0.25, 0.15, 0.05], max: [0.72, 0.85, 0.45]}}";
  for (const auto& [id, voxels] : landmarks("{count: " + std::to_string(in_region) + ", seed: 4, first_id: 1" + within)) {
    EXPECT_TRUE(region.contains(plain.centre(voxels[0]))) << id;
    EXPECT_TRUE(exposed(voxels[0])) << id;
  }
  EXPECT_THROW(load(kRandomBase + "landmarks:\n  random: {count: " + std::to_string(in_region + 1) +
                    ", seed: 4, first_id: 1" + within + "\n"),
               InputError);

  // Asking for every exposed voxel works; one more than there are is an error.
  const std::int64_t exposed_count = count_if(plain, [&](const Vector3i& v, Cell) { return exposed(v); });
  EXPECT_EQ(landmarks("{count: " + std::to_string(exposed_count) + ", seed: 3, first_id: 1}").size(),
            std::size_t(exposed_count));
  EXPECT_THROW(load(kRandomBase + "landmarks:\n  random: {count: " + std::to_string(exposed_count + 1) +
                    ", seed: 3, first_id: 1}\n"),
               InputError);
  // A region far larger than the world holds them all; one beside the world holds none.
  EXPECT_EQ(landmarks("{count: " + std::to_string(exposed_count) +
                      ", seed: 3, first_id: 1, within: {min: [-1e300, -1e300, -1e300], max: [1e300, 1e300, 1e300]}}")
                .size(),
            std::size_t(exposed_count));
  EXPECT_THROW(load(kRandomBase + "landmarks:\n  random: {count: 1, seed: 3, first_id: 1, "
                                  "within: {min: [2, 0, 0], max: [3, 1, 1]}}\n"),
               InputError);
}

TEST_F(SceneTest, RandomLandmarksFindTheExposedFacesOfUniformlyOccupiedBricks) {
  // A cube of 16³ voxels at 5 cm filling eight whole bricks of 8³ from the world's corner: its exposed voxels are
  // those on its three faces towards the free space, 16³ − 15³ = 721 (the others touch the world's edge or the cube).
  const std::string scene = kFineWorld + "objects:\n  - {box: {size: [0.8, 0.8, 0.8]}, pose: {position: [0.4, 0.4, 0.4]}, "
                                         "label: occupied}\n";
  const World plain = load(scene);
  ASSERT_EQ(count_label(plain, Label::occupied), 16 * 16 * 16);
  ASSERT_EQ(plain.dense_brick_count(), 0);  // eight uniformly occupied bricks, the rest uniformly free
  const World world = load(scene + "landmarks:\n  random: {count: 721, seed: 9, first_id: 1}\n");
  std::int64_t on_faces = 0;
  count_if(world, [&](const Vector3i& v, Cell cell) {
    if (cell.label == Label::landmark) on_faces += v.x() == 15 || v.y() == 15 || v.z() == 15;
    return false;
  });
  EXPECT_EQ(on_faces, 721);
  EXPECT_THROW(load(scene + "landmarks:\n  random: {count: 722, seed: 9, first_id: 1}\n"), InputError);
}

// --- shipped assets ---

TEST_F(SceneTest, ShippedScenesLoad) {
  for (const char* name : {"search_room.yaml", "search_room_unknown.yaml", "corridor.yaml", "table_object.yaml"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(load_scene((kAssets / "scenes" / name).string()));
  }
  const World room = load_scene((kAssets / "scenes" / "search_room.yaml").string());
  EXPECT_EQ(room.dims(), Vector3i(120, 80, 30));
  // The target: a 0.15 m cube = 3³ voxels of landmark 1, and nothing else is a landmark.
  EXPECT_EQ(count_if(room, [](const Vector3i&, Cell c) { return c == Cell::landmark(1); }), 27);
  EXPECT_EQ(count_label(room, Label::landmark), 27);
  EXPECT_EQ(room.at(*room.voxel_at({4.625, 2.025, 0.125})), Cell::landmark(1));

  const World start = load_scene((kAssets / "scenes" / "search_room_unknown.yaml").string());
  EXPECT_TRUE(start.at(*start.voxel_at({1.0, 2.0, 1.3})).is_free());
  EXPECT_EQ(start.at(*start.voxel_at({4.0, 2.0, 0.6})), Cell::unknown());  // where the obstacle really is

  const World corridor = load_scene((kAssets / "scenes" / "corridor.yaml").string());
  std::set<std::uint16_t> ids;
  count_if(corridor, [&](const Vector3i& v, Cell c) {
    if (c.label != Label::landmark) return false;
    EXPECT_TRUE(ids.insert(c.landmark_id).second);
    const double z = corridor.centre(v).z();
    EXPECT_TRUE(z > 0.3 && z < 2.2) << "landmark " << c.landmark_id << " off the walls at z " << z;
    return true;
  });
  EXPECT_EQ(ids.size(), 12u);
  EXPECT_TRUE(corridor.at(*corridor.voxel_at({5.0, 1.95, 1.0})).is_free());  // the door
  EXPECT_EQ(corridor.at(*corridor.voxel_at({3.0, 1.95, 1.0})), Cell::occupied());

  const World table = load_scene((kAssets / "scenes" / "table_object.yaml").string());
  const std::int64_t mug = count_if(table, [](const Vector3i&, Cell c) { return c == Cell::landmark(1); });
  // Mug volume: outer cylinder minus the inside, plus a small handle (≈ 3.4e-4 m³ = 340 voxels of 1 cm³).
  const double volume = std::numbers::pi * (0.045 * 0.045 * 0.1 - 0.033 * 0.033 * 0.09);
  EXPECT_NEAR(double(mug), volume / 1e-6, 0.15 * volume / 1e-6);
  EXPECT_TRUE(table.at(*table.voxel_at({0.1, 0.05, 0.8})).is_free());  // inside the cup
  EXPECT_EQ(table.at(*table.voxel_at({0.1 + 0.0455 + 0.028, 0.05, 0.815})), Cell::landmark(1));  // the handle
}

std::vector<std::vector<double>> read_csv(const fs::path& path, const std::string& header) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

TEST_F(SceneTest, ShippedPoseSetsAgreeAndSomeSeeTheTarget) {
  const auto quaternions = read_csv(kAssets / "poses" / "search_room_poses.csv", "x,y,z,qw,qx,qy,qz");
  const auto pan_tilt = read_csv(kAssets / "poses" / "search_room_pan_tilt.csv", "x,y,z,pan_deg,tilt_deg,roll_deg");
  nlohmann::json json;
  std::ifstream(kAssets / "poses" / "search_room_poses.json") >> json;
  ASSERT_EQ(quaternions.size(), pan_tilt.size());
  ASSERT_EQ(json.size(), pan_tilt.size());
  EXPECT_GE(pan_tilt.size(), 15u);

  const World room = load_scene((kAssets / "scenes" / "search_room.yaml").string());
  const Vector3d target(4.625, 2.025, 0.125);
  const Camera camera;
  int sees = 0, misses = 0;
  for (std::size_t i = 0; i < pan_tilt.size(); ++i) {
    SCOPED_TRACE("pose " + std::to_string(i));
    const auto& a = pan_tilt[i];
    const auto& q = quaternions[i];
    const double d = std::numbers::pi / 180;
    const Pose pose = pose_from_pan_tilt({a[0], a[1], a[2]}, a[3] * d, a[4] * d, a[5] * d);
    const Eigen::Quaterniond from_csv(q[3], q[4], q[5], q[6]);
    const Eigen::Quaterniond from_json(json[i]["qw"], json[i]["qx"], json[i]["qy"], json[i]["qz"]);
    EXPECT_NEAR(std::abs(from_csv.dot(Eigen::Quaterniond(pose.linear()))), 1.0, 1e-8);
    EXPECT_EQ(from_json.coeffs(), from_csv.coeffs());
    EXPECT_TRUE(Vector3d(q[0], q[1], q[2]).isApprox(pose.translation()));
    EXPECT_DOUBLE_EQ(double(json[i]["x"]), q[0]);
    EXPECT_GE(a[2], 1.2);
    EXPECT_LE(a[2], 1.4);
    EXPECT_TRUE(room.at(*room.voxel_at(pose.translation())).is_free());

    // The target centre is seen when it projects into the image and the segment to it crosses no occupied voxel.
    const Vector3d in_camera = pose.inverse() * target;
    const Eigen::Vector2d pixel(camera.fx * in_camera.x() / in_camera.z() + camera.cx,
                                camera.fy * in_camera.y() / in_camera.z() + camera.cy);
    bool in_view = in_camera.z() > 0 && pixel.x() > -0.5 && pixel.x() < camera.width - 0.5 && pixel.y() > -0.5 &&
                   pixel.y() < camera.height - 0.5;
    bool blocked = false;
    for (int step = 1; step < 1000; ++step) {
      const Vector3d at = pose.translation() + (target - pose.translation()) * (step / 1000.0);
      blocked = blocked || room.at(*room.voxel_at(at)).label == Label::occupied;
    }
    (in_view && !blocked ? sees : misses)++;
  }
  EXPECT_GE(sees, 3);
  EXPECT_GE(misses, 3);
}

// --- bad input: one InputError each, naming the file and the line ---

void expect_error_at(const std::function<void()>& action, const std::string& file, int line,
                     const std::string& field_part = "") {
  try {
    action();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_EQ(e.line(), line) << message;
    if (line > 0) {
      std::string where = ":";  // built in steps: GCC 12 warns falsely (-Wrestrict) on ":" + to_string(line)
      where += std::to_string(line);
      where += ":";
      EXPECT_NE(message.find(where), std::string::npos) << message;
    }
    EXPECT_NE(message.find(field_part), std::string::npos) << message;
  }
}

TEST_F(SceneTest, ErrorMissingFile) {
  const std::string path = (directory_ / "no_such_scene.yaml").string();
  expect_error_at([&] { load_scene(path); }, "no_such_scene.yaml", 0);
}

TEST_F(SceneTest, ErrorYamlSyntax) {
  const std::string text = kUnitWorld + "default: free: oops\n";
  const std::string path = write("syntax.yaml", text);
  expect_error_at([&] { load_scene(path); }, "syntax.yaml", line_containing(text, "oops"));
}

TEST_F(SceneTest, ErrorMissingResolution) {
  const std::string path = write("no_resolution.yaml", "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\n");
  expect_error_at([&] { load_scene(path); }, "no_resolution.yaml", 1, "resolution");
}

TEST_F(SceneTest, ErrorNegativeSize) {
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    box: {size: [0.2, -0.3, 0.2]}\n";
  const std::string path = write("negative.yaml", text);
  expect_error_at([&] { load_scene(path); }, "negative.yaml", line_containing(text, "-0.3"), "objects[0].box.size[1]");
}

TEST_F(SceneTest, ErrorNotANumber) {
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    sphere: {radius: 0.2}\n"
                                        "    pose: {position: [0.5, .nan, 0.5]}\n";
  const std::string path = write("nan.yaml", text);
  expect_error_at([&] { load_scene(path); }, "nan.yaml", line_containing(text, ".nan"), "objects[0].pose.position[1]");
}

TEST_F(SceneTest, ErrorUnknownKey) {
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    box: {sise: [0.2, 0.2, 0.2]}\n";
  const std::string path = write("typo.yaml", text);
  expect_error_at([&] { load_scene(path); }, "typo.yaml", line_containing(text, "sise"), "sise");
}

TEST_F(SceneTest, ErrorLandmarkWithoutId) {
  const std::string text = kUnitWorld + "objects:\n  - box: {size: [0.2, 0.2, 0.2]}\n    label: landmark\n";
  const std::string path = write("no_id.yaml", text);
  expect_error_at([&] { load_scene(path); }, "no_id.yaml", line_containing(text, "box:"), "objects[0].id");
}

TEST_F(SceneTest, ErrorMeshWithNoFaces) {
  write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    mesh: {file: points.obj}\n";
  const std::string path = write("no_faces.yaml", text);
  expect_error_at([&] { load_scene(path); }, "no_faces.yaml", line_containing(text, "points.obj"), "points.obj");
}

TEST_F(SceneTest, ErrorMeshWithNonFiniteVertex) {
  write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    mesh: {file: nan.obj}\n";
  const std::string path = write("nan_mesh.yaml", text);
  expect_error_at([&] { load_scene(path); }, "nan_mesh.yaml", line_containing(text, "nan.obj"), "nan.obj");
}

TEST_F(SceneTest, ErrorMissingMeshFile) {
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    mesh: {file: ../gone/missing.stl}\n";
  const std::string path = write("missing_mesh.yaml", text);
  expect_error_at([&] { load_scene(path); }, "missing_mesh.yaml", line_containing(text, "missing.stl"), "missing.stl");
}

TEST_F(SceneTest, ErrorOpenMesh) {
  write("open.obj", "v 0.1 0.1 0.1\nv 0.9 0.1 0.1\nv 0.1 0.9 0.1\nf 1 2 3\n");
  const std::string text = kUnitWorld + "objects:\n  - label: occupied\n    mesh: {file: open.obj}\n";
  const std::string path = write("open_mesh.yaml", text);
  expect_error_at([&] { load_scene(path); }, "open_mesh.yaml", line_containing(text, "open.obj"), "closed");
}

TEST_F(SceneTest, ErrorLandmarkPointNotOnOccupiedVoxel) {
  const std::string text = kUnitWorld + "landmarks:\n  points:\n    - {position: [0.5, 0.5, 0.5], id: 2}\n";
  const std::string path = write("free_point.yaml", text);
  expect_error_at([&] { load_scene(path); }, "free_point.yaml", line_containing(text, "position"), "occupied");
  const std::string outside = kUnitWorld + "landmarks:\n  points:\n    - {position: [1.5, 0.5, 0.5], id: 2}\n";
  const std::string outside_path = write("outside_point.yaml", outside);
  expect_error_at([&] { load_scene(outside_path); }, "outside_point.yaml", line_containing(outside, "1.5"), "bounds");
}

TEST_F(SceneTest, ErrorTextureMistakes) {
  const auto expect_texture_error = [&](const std::string& name, const std::string& object, const std::string& value,
                                        const std::string& expected) {
    const std::string text = kUnitWorld + "objects:\n  - {box: {size: [1, 1, 1]}, " + object + "}\n";
    const std::string path = write(name, text);
    try {
      load_scene(path);
      ADD_FAILURE() << name << ": no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), 4) << e.what();
      EXPECT_EQ(e.field(), "objects[0].texture") << e.what();
      EXPECT_EQ(e.value(), value) << e.what();
      EXPECT_NE(e.expected().find(expected), std::string::npos) << e.what();
    }
  };
  expect_texture_error("wood.yaml", "label: occupied, texture: wood", "wood", "noise or plain");
  expect_texture_error("case.yaml", "label: landmark, id: 2, texture: Plain", "Plain", "noise or plain");
  expect_texture_error("list.yaml", "label: occupied, texture: [plain]", "[plain]", "");
  expect_texture_error("free.yaml", "label: free, texture: plain", "plain", "occupied or landmark (label is free)");
  expect_texture_error("unknown.yaml", "label: unknown, texture: noise", "noise",
                       "occupied or landmark (label is unknown)");
  const std::string twice = kUnitWorld + "objects:\n  - label: occupied\n    box: {size: [1, 1, 1]}\n"
                                         "    texture: plain\n    texture: noise\n";
  expect_error_at([&] { load_scene(write("twice_texture.yaml", twice)); }, "twice_texture.yaml",
                  line_containing(twice, "texture: noise"), "texture");
}

TEST_F(SceneTest, ErrorShapeMistakes) {
  const std::string two = kUnitWorld + "objects:\n  - {box: {size: [1, 1, 1]}, sphere: {radius: 1}, label: occupied}\n";
  expect_error_at([&] { load_scene(write("two.yaml", two)); }, "two.yaml", line_containing(two, "sphere"), "exactly one");
  const std::string id = kUnitWorld + "objects:\n  - {box: {size: [1, 1, 1]}, label: occupied, id: 3}\n";
  expect_error_at([&] { load_scene(write("id.yaml", id)); }, "id.yaml", line_containing(id, "id: 3"), "objects[0].id");
  const std::string label = kUnitWorld + "objects:\n  - {box: {size: [1, 1, 1]}, label: ocupied}\n";
  expect_error_at([&] { load_scene(write("label.yaml", label)); }, "label.yaml", line_containing(label, "ocupied"), "ocupied");
  const std::string twice = "resolution: 0.1\nresolution: 0.2\nbounds: {min: [0, 0, 0], max: [1, 1, 1]}\n";
  expect_error_at([&] { load_scene(write("twice.yaml", twice)); }, "twice.yaml", 2, "resolution");
  const std::string away = kUnitWorld + "objects:\n  - {sphere: {radius: 0.1}, pose: {position: [5, 5, 5]}, label: occupied}\n";
  expect_error_at([&] { load_scene(write("away.yaml", away)); }, "away.yaml", line_containing(away, "sphere"), "overlaps");
  const std::string huge = "resolution: 0.0001\nbounds: {min: [0, 0, 0], max: [100, 100, 10]}\n";
  expect_error_at([&] { load_scene(write("huge.yaml", huge)); }, "huge.yaml", line_containing(huge, "bounds"), "bounds");
  // Issue 19: a box smaller than a voxel, between the centres, vanished without a word.
  const std::string tiny = kUnitWorld + "objects:\n  - {box: {size: [0.02, 0.02, 0.02]}, pose: {position: [0.5, 0.5, 0.5]}, label: occupied}\n";
  expect_error_at([&] { load_scene(write("tiny.yaml", tiny)); }, "tiny.yaml", line_containing(tiny, "box"), "voxel centre");
  // Resolutions float32 coordinates cannot carry (Embree aborted at 1e-40; at 8e39 every pixel was background).
  for (const std::string resolution : {"1e-40", "1e-300", "8e39"}) {
    const std::string text = "resolution: " + resolution + "\nbounds: {min: [0, 0, 0], max: [1, 1, 1]}\n";
    expect_error_at([&] { load_scene(write("res.yaml", text)); }, "res.yaml", 1, "0.0001 to 1000 m");
  }
}

}  // namespace
}  // namespace vantage
