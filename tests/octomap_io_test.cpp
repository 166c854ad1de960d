// OctoMap I/O against liboctomap itself: trees built and written with liboctomap's own API load to the labels
// placed by hand, worlds saved by us read back through liboctomap, and broken files of every kind raise
// InputError (never a crash: all cases run in this process).
#include "engine/error.h"
#include "engine/octomap_io.h"
#include "engine/scene.h"

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string scratch_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vantage_octomap_io_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string read_bytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

// The message must name every fragment (the path, and the line where one is meaningful).
void expect_input_error(const std::function<void()>& action, const std::vector<std::string>& fragments) {
  try {
    action();
    ADD_FAILURE() << "no InputError; expected one mentioning " << fragments.front();
  } catch (const InputError& error) {
    const std::string message = error.what();
    for (const std::string& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' missing in: " << message;
  } catch (const std::exception& error) {
    ADD_FAILURE() << "not an InputError: " << error.what();
  }
}

// 1-based number of the header line starting with `prefix`, counted in the file liboctomap wrote.
int line_of(const std::string& bytes, const std::string& prefix) {
  const auto at = bytes.find("\n" + prefix);
  return at == std::string::npos ? -1 : int(std::count(bytes.begin(), bytes.begin() + long(at) + 1, '\n')) + 1;
}

std::size_t body_offset(const std::string& bytes) { return bytes.find("\ndata\n") + 6; }

std::string replace_line(const std::string& bytes, const std::string& prefix, const std::string& replacement) {
  const auto start = bytes.find("\n" + prefix) + 1;
  const auto end = bytes.find('\n', start);
  return bytes.substr(0, start) + replacement + bytes.substr(end);
}

// The hand-placed reference map at 0.1 m (voxel faces on multiples of 0.1):
//   A occupied voxel [0,0.1)×[0,0.1)×[0,0.1)
//   B free voxel     [-0.3,-0.2)×[0.1,0.2)×[0,0.1)
//   C occupied 2×2×2 block [0.2,0.4)³ — eight siblings, which liboctomap prunes into one depth-15 leaf
//   D free voxel     [0,0.1)×[-0.2,-0.1)×[0.4,0.5)
// Its bounding box is [-0.3,0.4]×[-0.2,0.4]×[0,0.5]: 7×6×5 voxels.
constexpr double kRes = 0.1;
const Eigen::Vector3d kCentreA(0.05, 0.05, 0.05);
const Eigen::Vector3d kCentreB(-0.25, 0.15, 0.05);
const Eigen::Vector3d kCentreD(0.05, -0.15, 0.45);
std::vector<Eigen::Vector3d> block_c_centres() {
  std::vector<Eigen::Vector3d> centres;
  for (double x : {0.25, 0.35})
    for (double y : {0.25, 0.35})
      for (double z : {0.25, 0.35}) centres.emplace_back(x, y, z);
  return centres;
}

octomap::point3d to_point(const Eigen::Vector3d& p) { return octomap::point3d(float(p.x()), float(p.y()), float(p.z())); }

std::unique_ptr<octomap::OcTree> make_reference_tree() {
  auto tree = std::make_unique<octomap::OcTree>(kRes);
  tree->updateNode(to_point(kCentreA), true);
  tree->updateNode(to_point(kCentreB), false);
  tree->updateNode(to_point(kCentreD), false);
  for (const Eigen::Vector3d& centre : block_c_centres()) tree->updateNode(to_point(centre), true);
  tree->prune();
  return tree;
}

std::string write_reference_file(const std::string& extension) {
  const std::string path = scratch_path("reference" + extension);
  auto tree = make_reference_tree();
  if (extension == ".bt")
    EXPECT_TRUE(tree->writeBinary(path));
  else
    EXPECT_TRUE(tree->write(path));
  return path;
}

struct LabelCounts {
  int free = 0, occupied = 0, unknown = 0, landmark = 0;
};
LabelCounts count_labels(const World& world) {
  LabelCounts counts;
  for (int z = 0; z < world.dims().z(); ++z)
    for (int y = 0; y < world.dims().y(); ++y)
      for (int x = 0; x < world.dims().x(); ++x) switch (world.at({x, y, z}).label) {
          case Label::free: ++counts.free; break;
          case Label::occupied: ++counts.occupied; break;
          case Label::unknown: ++counts.unknown; break;
          case Label::landmark: ++counts.landmark; break;
        }
  return counts;
}

Label label_at(const World& world, const Eigen::Vector3d& point) {
  const auto voxel = world.voxel_at(point);
  EXPECT_TRUE(voxel.has_value()) << point.transpose();
  return voxel ? world.at(*voxel).label : Label::landmark;
}

void expect_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected) {
  EXPECT_TRUE(actual.isApprox(expected, 1e-9) || (actual - expected).norm() < 1e-9)
      << actual.transpose() << " vs " << expected.transpose();
}

TEST(OctomapIoReference, PrunedBlockIsOneLeafInTheLibrarysTree) {
  auto tree = make_reference_tree();
  int depth15_leaves = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) depth15_leaves += it.getDepth() == 15;
  EXPECT_EQ(depth15_leaves, 1);
}

class OctomapIoFormat : public testing::TestWithParam<std::string> {};

TEST_P(OctomapIoFormat, LoadsTheLibrarysFileToTheHandPlacedLabels) {
  const World world = load_octomap(write_reference_file(GetParam()));
  EXPECT_DOUBLE_EQ(world.resolution(), kRes);
  expect_near(world.origin(), Eigen::Vector3d(-0.3, -0.2, 0.0));
  EXPECT_EQ(world.dims(), Eigen::Vector3i(7, 6, 5));
  EXPECT_EQ(label_at(world, kCentreA), Label::occupied);
  EXPECT_EQ(label_at(world, kCentreB), Label::free);
  EXPECT_EQ(label_at(world, kCentreD), Label::free);
  for (const Eigen::Vector3d& centre : block_c_centres()) EXPECT_EQ(label_at(world, centre), Label::occupied);
  const LabelCounts counts = count_labels(world);
  EXPECT_EQ(counts.occupied, 9);
  EXPECT_EQ(counts.free, 2);
  EXPECT_EQ(counts.unknown, 7 * 6 * 5 - 11);
  EXPECT_EQ(counts.landmark, 0);
}

TEST_P(OctomapIoFormat, BoundsClipTheTree) {
  const std::string path = write_reference_file(GetParam());
  // [0,0.3)³: A at voxel (0,0,0) and the corner voxel [0.2,0.3)³ of block C; B and D lie outside.
  const World clipped = load_octomap(path, Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.3)));
  expect_near(clipped.origin(), Eigen::Vector3d::Zero());
  EXPECT_EQ(clipped.dims(), Eigen::Vector3i(3, 3, 3));
  EXPECT_EQ(clipped.at({0, 0, 0}).label, Label::occupied);
  EXPECT_EQ(clipped.at({2, 2, 2}).label, Label::occupied);
  const LabelCounts clipped_counts = count_labels(clipped);
  EXPECT_EQ(clipped_counts.occupied, 2);
  EXPECT_EQ(clipped_counts.free, 0);
  EXPECT_EQ(clipped_counts.unknown, 25);

  // Bounds wider than the tree, not on the grid: rounded outward to [-1.0,1.0]³ = 20³ voxels.
  const World wide = load_octomap(path, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.95), Eigen::Vector3d::Constant(0.97)));
  expect_near(wide.origin(), Eigen::Vector3d::Constant(-1.0));
  EXPECT_EQ(wide.dims(), Eigen::Vector3i(20, 20, 20));
  EXPECT_EQ(wide.at({10, 10, 10}).label, Label::occupied);  // A
  EXPECT_EQ(wide.at({7, 11, 10}).label, Label::free);       // B
  const LabelCounts wide_counts = count_labels(wide);
  EXPECT_EQ(wide_counts.occupied, 9);
  EXPECT_EQ(wide_counts.free, 2);
  EXPECT_EQ(wide_counts.unknown, 8000 - 11);
}

TEST_P(OctomapIoFormat, EmptyTreeNeedsBounds) {
  const std::string path = scratch_path("empty" + GetParam());
  octomap::OcTree tree(kRes);
  if (GetParam() == ".bt")
    ASSERT_TRUE(tree.writeBinary(path));
  else
    ASSERT_TRUE(tree.write(path));
  expect_input_error([&] { load_octomap(path); }, {path});
  const World world = load_octomap(path, Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5)));
  EXPECT_EQ(count_labels(world).unknown, 125);
}

// Our writer, checked voxel by voxel through liboctomap's reader and search.
TEST_P(OctomapIoFormat, SavedWorldReadsBackThroughTheLibrary) {
  World world(Eigen::Vector3d(-0.5, 0.2, -0.1), kRes, Eigen::Vector3i(40, 36, 24), Cell::unknown());
  world.fill({0, 0, 0}, {40, 36, 16}, Cell::free());  // whole uniform bricks: the block fast path
  world.set({3, 4, 2}, Cell::occupied());
  world.set({20, 20, 10}, Cell::occupied());
  world.set({30, 5, 12}, Cell::landmark(7));
  world.set({39, 35, 23}, Cell::occupied());  // alone in the unknown part
  world.set({0, 0, 20}, Cell::free());
  const std::string path = scratch_path("saved" + GetParam());
  save_octomap(world, path);

  std::unique_ptr<octomap::OcTree> tree;
  if (GetParam() == ".bt") {
    tree = std::make_unique<octomap::OcTree>(kRes);
    ASSERT_TRUE(tree->readBinary(path));
  } else {
    tree.reset(dynamic_cast<octomap::OcTree*>(octomap::AbstractOcTree::read(path)));
    ASSERT_NE(tree, nullptr);
  }
  EXPECT_DOUBLE_EQ(tree->getResolution(), kRes);
  int mismatches = 0;
  for (int z = 0; z < 24; ++z)
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 40; ++x) {
        const Cell cell = world.at({x, y, z});
        const octomap::OcTreeNode* node = tree->search(to_point(world.centre({x, y, z})));
        const bool ok = cell.label == Label::unknown ? node == nullptr
                                                     : node != nullptr && tree->isNodeOccupied(node) == cell.is_solid();
        mismatches += !ok;
      }
  EXPECT_EQ(mismatches, 0);

  // And back through our loader over the same region: every label survives, the landmark with its id through the
  // landmark file beside the tree (the tree has it as plain occupied, above).
  ASSERT_TRUE(fs::exists(landmark_file_of(path)));
  const World loaded = load_octomap(path, world.bounds());
  ASSERT_EQ(loaded.dims(), world.dims());
  expect_near(loaded.origin(), world.origin());
  int differences = 0;
  for (int z = 0; z < 24; ++z)
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 40; ++x) differences += loaded.at({x, y, z}) != world.at({x, y, z});
  EXPECT_EQ(differences, 0);
  EXPECT_EQ(loaded.at({30, 5, 12}), Cell::landmark(7));

  // Saved again without its landmark, the old landmark file goes: it would otherwise come back with the new map.
  world.set({30, 5, 12}, Cell::occupied());
  save_octomap(world, path);
  EXPECT_FALSE(fs::exists(landmark_file_of(path)));
  EXPECT_EQ(load_octomap(path, world.bounds()).at({30, 5, 12}), Cell::occupied());
}

// The shipped scenes with landmarks (objects of one id, one voxel per id, an object of two parts) written as an
// OctoMap and read back: every voxel's label and id, over the scene's bounds (the tree has no unknown leaves, so
// where the scene's border is unknown the loaded world is smaller and the rest reads as unknown).
TEST_P(OctomapIoFormat, SceneToOctomapRoundTripKeepsEveryLabelAndId) {
  for (const std::string scene : {"search_room", "table_object", "corridor"}) {
    const World world = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/" + scene + ".yaml");
    const std::string path = scratch_path(scene + GetParam());
    save_octomap(world, path);
    const World loaded = load_octomap(path);
    std::int64_t compared = 0, differences = 0, landmarks = 0;
    const Eigen::Vector3i dims = world.dims();
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y)
        for (int x = 0; x < dims.x(); ++x) {
          const Cell expected = world.at({x, y, z});
          const Eigen::Vector3d centre = world.centre({x, y, z});
          const Eigen::Vector3i there = ((centre - loaded.origin()) / loaded.resolution()).array().floor().cast<int>();
          const Cell actual = loaded.contains(there) ? loaded.at(there) : Cell::unknown();
          ++compared;
          differences += actual != expected;
          landmarks += expected.label == Label::landmark;
        }
    EXPECT_EQ(differences, 0) << scene << ": of " << compared << " voxels";
    EXPECT_GT(landmarks, 0) << scene;
  }
}

TEST(OctomapIoBadInput, ALandmarkFileThatDoesNotFitItsMapNamesTheLineAndField) {
  World world(Eigen::Vector3d(0, 0, 0), kRes, Eigen::Vector3i(8, 8, 8), Cell::free());
  world.set({2, 3, 4}, Cell::landmark(9));
  world.set({5, 5, 5}, Cell::occupied());
  const std::string path = scratch_path("landmarks.bt");
  save_octomap(world, path);
  const std::string good = read_bytes(landmark_file_of(path));
  const auto centre_of = [&](Eigen::Vector3i voxel) {
    const Eigen::Vector3d c = world.centre(voxel);
    return std::to_string(c.x()) + "," + std::to_string(c.y()) + "," + std::to_string(c.z());
  };
  const auto with = [&](const std::string& text, const std::vector<std::string>& fragments) {
    write_bytes(landmark_file_of(path), text);
    expect_input_error([&] { load_octomap(path); }, fragments);
  };
  with("x,y,z,id\n" + centre_of({1, 1, 1}) + ",4\n", {landmark_file_of(path), ":2", "x,y,z", "free"});
  with("# a comment\nx,y,z,id\n" + centre_of({5, 5, 5}) + ",0\n", {":3", "'id'", "1 to 65535"});
  with("x,y,z,id\n0.1,0.2\n", {":2", "4 comma-separated"});
  with("x,y,z,id\n0.11,0.25,0.45,3\n", {":2", "voxel centre"});
  with("id,x,y,z\n", {":1", "header"});
  with("x,y,z,id\n" + centre_of({5, 5, 5}) + ",3\n" + centre_of({5, 5, 5}) + ",4\n", {":3", "a landmark already"});
  // A row of a voxel the loaded bounds leave out is outside what was asked for, like the tree's leaves there.
  write_bytes(landmark_file_of(path), good);
  const World part = load_octomap(path, Eigen::AlignedBox3d(Eigen::Vector3d(0.4, 0, 0), Eigen::Vector3d(0.8, 0.8, 0.8)));
  EXPECT_EQ(load_octomap(path).at({2, 3, 4}), Cell::landmark(9));
  EXPECT_EQ(part.dims().x(), 4);
}

INSTANTIATE_TEST_SUITE_P(Formats, OctomapIoFormat, testing::Values(std::string(".bt"), std::string(".ot")));

// Millions of voxels, half of them single unprunable leaves, through both directions. How long they take is a
// benchmark's business (the times are printed), not an assertion: these machines are shared and noisy.
TEST(OctomapIoScale, MillionsOfVoxelsRoundTrip) {
  const Eigen::Vector3i dims(200, 200, 60);  // 2.4 M voxels
  World world(Eigen::Vector3d(-10.0, -10.0, 0.0), 0.05, dims, Cell::free());
  world.fill({0, 0, 0}, {200, 200, 1}, Cell::occupied());
  world.fill({0, 0, 40}, {200, 200, 60}, Cell::unknown());
  for (int z = 10; z < 40; ++z)  // a 3-D checkerboard slab, 1.2 M voxels liboctomap cannot prune
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 200; ++x)
        if ((x + y + z) % 2 == 0) world.set({x, y, z}, Cell::occupied());
  const std::string path = scratch_path("scale.bt");
  const auto start = std::chrono::steady_clock::now();
  save_octomap(world, path);
  const auto saved = std::chrono::steady_clock::now();
  const World loaded = load_octomap(path);
  const auto end = std::chrono::steady_clock::now();
  const double save_s = std::chrono::duration<double>(saved - start).count();
  const double load_s = std::chrono::duration<double>(end - saved).count();
  std::printf("save %.2f s, load %.2f s\n", save_s, load_s);
  // The tree's bounding box is the known part: z from 0 to 40 voxels.
  EXPECT_EQ(loaded.dims(), Eigen::Vector3i(200, 200, 40));
  int differences = 0;
  for (int z = 0; z < 40; ++z)
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 200; ++x) differences += loaded.at({x, y, z}) != world.at({x, y, z});
  EXPECT_EQ(differences, 0);
}

// --- bad input: each throws InputError naming the file ---

TEST(OctomapIoBadInput, MissingFile) {
  const std::string path = scratch_path("does_not_exist.bt");
  expect_input_error([&] { load_octomap(path); }, {path});
}

TEST(OctomapIoBadInput, UnknownExtension) {
  const std::string path = scratch_path("map.pcd");
  write_bytes(path, read_bytes(write_reference_file(".bt")));
  expect_input_error([&] { load_octomap(path); }, {path, ".pcd"});
  const std::string out = scratch_path("out.vox");
  expect_input_error([&] { save_octomap(World({0, 0, 0}, kRes, {2, 2, 2}), out); }, {out, ".vox"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(OctomapIoBadInput, EmptyFile) {
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string path = scratch_path("empty_file" + extension);
    write_bytes(path, "");
    expect_input_error([&] { load_octomap(path); }, {path + ":1"});
  }
}

TEST(OctomapIoBadInput, WrongMagicLine) {
  const std::string real = read_bytes(write_reference_file(".bt"));
  const std::string path = scratch_path("wrong_magic.bt");
  write_bytes(path, "# Not an octree\n" + real.substr(real.find('\n') + 1));
  expect_input_error([&] { load_octomap(path); }, {path + ":1", "Not an octree"});
  // A full-format file renamed .bt is not the binary format.
  write_bytes(path, read_bytes(write_reference_file(".ot")));
  expect_input_error([&] { load_octomap(path); }, {path + ":1"});
}

TEST(OctomapIoBadInput, BadResNanZeroNegative) {
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string real = read_bytes(write_reference_file(extension));
    const int res_line = line_of(real, "res ");
    ASSERT_GT(res_line, 1);
    // 1e-40, 1e-300 and 8e39 (issue 19: Embree aborted, or every pixel was background) are outside what float32
    // coordinates resolve.
    for (const std::string value : {"nan", "0", "-1", "inf", "0.1x", "1e-40", "1e-300", "8e39"}) {
      const std::string path = scratch_path("bad_res" + extension);
      write_bytes(path, replace_line(real, "res ", "res " + value));
      expect_input_error([&] { load_octomap(path); }, {path + ":" + std::to_string(res_line), "'res'", value});
    }
  }
}

TEST(OctomapIoBadInput, BadSizeValue) {
  const std::string real = read_bytes(write_reference_file(".bt"));
  const int size_line = line_of(real, "size ");
  for (const std::string value : {"-1", "12abc", "99999999999"}) {
    const std::string path = scratch_path("bad_size.bt");
    write_bytes(path, replace_line(real, "size ", "size " + value));
    expect_input_error([&] { load_octomap(path); }, {path + ":" + std::to_string(size_line), "'size'", value});
  }
}

TEST(OctomapIoBadInput, SizeDisagreesWithBody) {
  auto tree = make_reference_tree();
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string real = read_bytes(write_reference_file(extension));
    const int size_line = line_of(real, "size ");
    const std::string path = scratch_path("size_mismatch" + extension);
    // One node more than the body holds, and one fewer (a check for only the first survived the mutation check).
    for (const std::size_t size : {tree->size() + 1, tree->size() - 1}) {
      write_bytes(path, replace_line(real, "size ", "size " + std::to_string(size)));
      expect_input_error([&] { load_octomap(path); },
                         {path + ":" + std::to_string(size_line), "'size'",
                          "the " + std::to_string(tree->size()) + " nodes the body holds"});
    }
  }
}

TEST(OctomapIoBadInput, HeaderWithoutDataLineOrFields) {
  const std::string path = scratch_path("no_data.bt");
  write_bytes(path, "# Octomap OcTree binary file\nid OcTree\nsize 3\nres 0.1\n");
  expect_input_error([&] { load_octomap(path); }, {path + ":5"});
  write_bytes(path, "# Octomap OcTree binary file\nid OcTree\nres 0.1\ndata\n");
  expect_input_error([&] { load_octomap(path); }, {path + ":4", "'size'"});
  write_bytes(path, "# Octomap OcTree binary file\nid OcTree\nsize 3\ncolour red\nres 0.1\ndata\n");
  expect_input_error([&] { load_octomap(path); }, {path + ":4", "colour"});
}

TEST(OctomapIoBadInput, TruncatedBodyAtSeveralOffsets) {
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string real = read_bytes(write_reference_file(extension));
    const std::size_t body = body_offset(real);
    ASSERT_LT(body, real.size());
    const std::string path = scratch_path("truncated" + extension);
    // A .ot node record is a 4-byte log-odds and a child byte: body + 4 and body + 9 leave exactly the log-odds of
    // the first and second records, so a guard that checked for only sizeof(float) would read past the end.
    for (std::size_t cut : {body, body + 1, body + 2, body + 3, body + 4, body + 5, body + 9, (body + real.size()) / 2,
                            real.size() - 1}) {
      write_bytes(path, real.substr(0, cut));
      expect_input_error([&] { load_octomap(path); }, {path, "byte offset"});
    }
    for (std::size_t cut : {std::size_t(10), body / 2, body - 1}) {  // inside the text header
      write_bytes(path, real.substr(0, cut));
      expect_input_error([&] { load_octomap(path); }, {path});
    }
  }
}

// Every cut that leaves part of a record names that record: records follow one another from the body's start
// (2 bytes in .bt, 5 in .ot), so a cut c bytes into the body is inside record c / size, which starts at
// body + size * (c / size). A guard that asked for fewer bytes than a record (1 of the 2 of .bt) survived the
// test above, which only looks for "byte offset" (tests/mutation_check.py).
TEST(OctomapIoBadInput, ACutInsideARecordNamesThatRecord) {
  for (const auto& [extension, record] : {std::pair<std::string, std::size_t>{".bt", 2}, {".ot", 5}}) {
    const std::string real = read_bytes(write_reference_file(extension));
    const std::size_t body = body_offset(real);
    const std::string path = scratch_path("cut" + extension);
    int partial_cuts = 0;
    for (std::size_t into = 1; body + into < real.size() && into < 40; ++into) {
      if (into % record == 0) continue;  // a cut between records: the next record is missing, not partial
      write_bytes(path, real.substr(0, body + into));
      try {
        load_octomap(path);
        ADD_FAILURE() << extension << " cut " << into << " bytes into the body was accepted";
      } catch (const InputError& error) {
        const std::size_t start = body + record * (into / record);
        EXPECT_EQ(error.expected(), "a " + std::to_string(record) + "-byte node record starting at byte offset " +
                                        std::to_string(start))
            << extension << " cut " << into << ": " << error.what();
      }
      ++partial_cuts;
    }
    EXPECT_GT(partial_cuts, 5) << extension;
  }
}

TEST(OctomapIoBadInput, HostileBodyOfInfiniteNesting) {
  const std::string header_bt = "# Octomap OcTree binary file\nid OcTree\nsize 100000\nres 0.1\ndata\n";
  const std::string path_bt = scratch_path("hostile.bt");
  write_bytes(path_bt, header_bt + std::string(20000, '\xff'));  // every child "has children", forever
  expect_input_error([&] { load_octomap(path_bt); }, {path_bt, "byte offset"});

  const std::string header_ot = "# Octomap OcTree file\nid OcTree\nsize 100000\nres 0.1\ndata\n";
  const std::string path_ot = scratch_path("hostile.ot");
  write_bytes(path_ot, header_ot + std::string(20000, '\xff'));  // log-odds NaN, then all children present
  expect_input_error([&] { load_octomap(path_ot); }, {path_ot, "byte offset"});
  std::string nesting;  // finite log-odds 0, all eight children present, forever
  for (int i = 0; i < 4000; ++i) nesting += std::string(4, '\0') + '\xff';
  write_bytes(path_ot, header_ot + nesting);
  expect_input_error([&] { load_octomap(path_ot); }, {path_ot, "byte offset"});
}

// A chain of single children reaches the leaf level (depth 16, one voxel) after 16 inner records; a 17th inner
// record would put children below the leaves. The depth guard must allow the first and refuse the second at the
// 17th record's offset (a guard off by one level survived every other test: tests/mutation_check.py).
TEST(OctomapIoBadInput, AChainOfChildrenMayReachTheLeafLevelButNotGoBelowIt) {
  const auto chain = [](int inner_records) {
    const std::string header = "# Octomap OcTree file\nid OcTree\nsize " + std::to_string(inner_records + 1) +
                               "\nres 0.1\ndata\n";
    std::string body;
    for (int k = 0; k < inner_records; ++k) body += std::string(4, '\0') + '\x01';  // log-odds 0, child 0 only
    body += std::string(4, '\0') + '\0';                                          // the leaf
    return std::pair(header, body);
  };
  const std::string path = scratch_path("chain.ot");
  const auto [header16, body16] = chain(16);
  write_bytes(path, header16 + body16);
  const World leaf = load_octomap(path);
  EXPECT_EQ(leaf.voxel_count(), 1);
  const auto [header17, body17] = chain(17);
  write_bytes(path, header17 + body17);
  expect_input_error([&] { load_octomap(path); },
                     {path, "node deeper than the tree at byte offset " + std::to_string(header17.size() + 16 * 5)});
}

// The .bt form of the chain below: a record at depth d lists the children at depth d + 1 (2 bits each; 3 = has a
// record of its own). Records at depths 0..14 with child 0 inner and one at depth 15 with a leaf reach the leaf
// level; an inner child at depth 16 is refused at the 16th record.
TEST(OctomapIoBadInput, ABinaryChainMayReachTheLeafLevelButNotGoBelowIt) {
  const auto chain = [](int inner_records) {
    std::string body;
    for (int k = 0; k < inner_records; ++k) body += std::string("\x03\x00", 2);  // child 0 has a record
    body += std::string("\x02\x00", 2);                                          // child 0 an occupied leaf
    const std::string header = "# Octomap OcTree binary file\nid OcTree\nsize " +
                               std::to_string(inner_records + 2) + "\nres 0.1\ndata\n";
    return std::pair(header, body);
  };
  const std::string path = scratch_path("chain.bt");
  const auto [header15, body15] = chain(15);
  write_bytes(path, header15 + body15);
  EXPECT_EQ(load_octomap(path).voxel_count(), 1);
  const auto [header16, body16] = chain(16);
  write_bytes(path, header16 + body16);
  expect_input_error([&] { load_octomap(path); },
                     {path, "node deeper than the tree at byte offset " + std::to_string(header16.size() + 15 * 2)});
}

// A record whose log-odds is NaN or infinite, in a chain that is otherwise a valid one-voxel tree (see below): only
// the finiteness check can refuse it (the all-0xff body above is refused by the depth guard as well).
TEST(OctomapIoBadInput, ANonFiniteLogOddsIsRefusedWhereNothingElseIsWrong) {
  const std::string header = "# Octomap OcTree file\nid OcTree\nsize 17\nres 0.1\ndata\n";
  std::string body;
  for (int k = 0; k < 16; ++k) body += std::string(4, '\0') + '\x01';
  body += std::string(5, '\0');
  const std::string path = scratch_path("nan.ot");
  for (const float log_odds : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::string bad = body;
    std::memcpy(bad.data() + 16 * 5, &log_odds, sizeof log_odds);  // the leaf's value
    write_bytes(path, header + bad);
    try {
      load_octomap(path);
      ADD_FAILURE() << "a non-finite log-odds was accepted";
    } catch (const InputError& error) {
      EXPECT_EQ(error.expected(), "finite log-odds") << error.what();
      EXPECT_NE(error.value().find("byte offset " + std::to_string(header.size() + 16 * 5)), std::string::npos)
          << error.what();
    }
  }
}

TEST(OctomapIoBadInput, InnerNodeWithoutChildren) {
  // Root says child 0 has children (code 3 in bits 0-1), whose record then lists none.
  const std::string path = scratch_path("childless.bt");
  write_bytes(path, std::string("# Octomap OcTree binary file\nid OcTree\nsize 2\nres 0.1\ndata\n") + '\x03' +
                        '\x00' + '\x00' + '\x00');
  expect_input_error([&] { load_octomap(path); }, {path, "byte offset"});
}

TEST(OctomapIoBadInput, TrailingGarbage) {
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string path = scratch_path("trailing" + extension);
    write_bytes(path, read_bytes(write_reference_file(extension)) + "garbage");
    expect_input_error([&] { load_octomap(path); }, {path, "trailing"});
  }
}

TEST(OctomapIoBadInput, WrongIdFromARealColorOcTree) {
  octomap::ColorOcTree colour(kRes);
  colour.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  const std::string path_ot = scratch_path("colour.ot");
  ASSERT_TRUE(colour.write(path_ot));
  const std::string bytes = read_bytes(path_ot);
  expect_input_error([&] { load_octomap(path_ot); }, {path_ot + ":" + std::to_string(line_of(bytes, "id ")), "ColorOcTree"});
  const std::string path_bt = scratch_path("colour.bt");
  ASSERT_TRUE(colour.writeBinary(path_bt));
  expect_input_error([&] { load_octomap(path_bt); }, {path_bt, "ColorOcTree"});
}

TEST(OctomapIoBadInput, RandomlyCorruptedFilesNeverCrash) {
  std::mt19937 random(12345);
  for (const std::string extension : {".bt", ".ot"}) {
    const std::string real = read_bytes(write_reference_file(extension));
    const std::size_t body = body_offset(real);
    const std::string path = scratch_path("corrupted" + extension);
    for (int trial = 0; trial < 300; ++trial) {
      std::string bytes = real;
      const int flips = 1 + int(random() % 4);
      const std::size_t from = trial % 2 == 0 ? body : 0;  // odd trials may hit the text header too
      for (int f = 0; f < flips; ++f) bytes[from + random() % (bytes.size() - from)] = char(random() % 256);
      write_bytes(path, bytes);
      try {
        load_octomap(path);  // a corruption may still be a valid tree
      } catch (const InputError& error) {
        EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
      }
    }
  }
}

TEST(OctomapIoBadInput, HugeExtentNeedsBounds) {
  // Two voxels 6.5 km apart at 0.1 m: a valid tree whose box (65536³ voxels) no brick table could hold.
  octomap::OcTree tree(kRes);
  tree.updateNode(octomap::point3d(-3276.75f, -3276.75f, -3276.75f), true);
  tree.updateNode(octomap::point3d(3276.75f, 3276.75f, 3276.75f), true);
  const std::string path = scratch_path("huge.bt");
  ASSERT_TRUE(tree.writeBinary(path));
  expect_input_error([&] { load_octomap(path); }, {path, "'bounds'"});
  const World corner = load_octomap(path, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(3276.0), Eigen::Vector3d::Constant(3276.8)));
  EXPECT_EQ(count_labels(corner).occupied, 1);
}

TEST(OctomapIoBadInput, SaveRejectsOffGridOrigin) {
  const std::string path = scratch_path("off_grid.bt");
  expect_input_error([&] { save_octomap(World({0.03, 0, 0}, kRes, {2, 2, 2}), path); }, {path, "'origin'"});
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace vantage
