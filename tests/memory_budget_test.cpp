// The memory budget (engine/memory_budget.h): sizes parsed strictly, a world refused before an allocation that
// would take it over the limit (its brick table, each dense brick, counted by hand below), the readers naming
// their file, and messages that stay one printable line whatever bytes the input held.
#include "engine/error.h"
#include "engine/memory_budget.h"
#include "engine/octomap_io.h"
#include "engine/scene.h"
#include "engine/world.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>


namespace vantage {
namespace {

// Sets a budget for one test and puts the previous one back.
class Budget {
 public:
  explicit Budget(std::uint64_t bytes) : saved_(memory_budget()) { set_memory_budget({bytes, "the test's limit"}); }
  ~Budget() { set_memory_budget(saved_); }

 private:
  MemoryBudget saved_;
};

TEST(MemoryBudget, SizesAreParsedInBinaryUnitsAndAnythingElseIsRefused) {
  EXPECT_EQ(parse_byte_size("1073741824", "--max-memory"), std::uint64_t(1) << 30);
  EXPECT_EQ(parse_byte_size("8G", "--max-memory"), std::uint64_t(8) << 30);
  EXPECT_EQ(parse_byte_size("8gib", "--max-memory"), std::uint64_t(8) << 30);
  EXPECT_EQ(parse_byte_size("1.5GiB", "--max-memory"), std::uint64_t(3) << 29);
  EXPECT_EQ(parse_byte_size("500M", "--max-memory"), std::uint64_t(500) << 20);
  EXPECT_EQ(parse_byte_size("2T", "--max-memory"), std::uint64_t(2) << 40);
  for (const char* bad : {"", "G", "8X", "0", "0.4", "-1", "+1G", "1e9", "nan", "inf", "8 G", "2000P", "1..5G",
                          "9999999T"}) {
    const InputError error = expect_input_error([&] { parse_byte_size(bad, "--max-memory"); });
    EXPECT_EQ(error.file(), "--max-memory") << bad;
    EXPECT_EQ(error.value(), bad);
  }
}

TEST(MemoryBudget, TheDefaultIsAShareOfPhysicalMemory) {
  const std::uint64_t physical = physical_memory_bytes();
  ASSERT_GT(physical, 0u) << "sysconf gives the physical memory on Linux";
  EXPECT_EQ(default_memory_budget().limit_bytes, physical / 4 * 3);
}

TEST(MemoryBudget, ABrickTableOverTheLimitIsRefusedBeforeItIsAllocated) {
  // 2048^3 voxels are 256^3 = 16.8 M bricks: a table of hundreds of MiB, refused under a 64 MiB limit.
  const Budget budget(std::uint64_t(64) << 20);
  const InputError error = expect_input_error([] { World({0, 0, 0}, 0.01, {2048, 2048, 2048}); });
  EXPECT_EQ(error.field(), "memory");
  EXPECT_NE(error.expected().find("at most 64.0 MiB"), std::string::npos) << error.what();
  EXPECT_NE(error.expected().find("2048 x 2048 x 2048"), std::string::npos) << error.what();
  EXPECT_NO_THROW(World({0, 0, 0}, 0.01, {256, 256, 256}));  // 32^3 bricks: well under
}

TEST(MemoryBudget, EachDenseBrickIsCountedAndAFreedOneMakesRoomAgain) {
  World world({0, 0, 0}, 0.1, {80, 8, 8}, Cell::free());  // 10 bricks in a row along x
  // A dense brick holds 8^3 cells of 4 bytes (label and landmark id): 2048 bytes. Room for exactly 3.
  ASSERT_EQ(sizeof(Cell) * kBrickVoxels, 2048u);
  const Budget budget(world.memory_bytes() + 3 * 2048);
  for (int brick = 0; brick < 3; ++brick) world.set({brick * 8, 0, 0}, Cell::occupied());
  EXPECT_EQ(world.memory_bytes(), memory_budget().limit_bytes);
  const InputError error = expect_input_error([&] { world.set({3 * 8, 0, 0}, Cell::occupied()); });
  EXPECT_EQ(error.field(), "memory");
  EXPECT_NE(error.expected().find("3 mixed bricks so far"), std::string::npos) << error.what();
  EXPECT_EQ(world.at({24, 0, 0}), Cell::free()) << "the refused write left the world as it was";
  EXPECT_EQ(world.dense_brick_count(), 3);
  // A write that needs no new brick is fine; making brick 0 uniform again frees room for brick 3.
  EXPECT_NO_THROW(world.set({1, 0, 0}, Cell::occupied()));
  world.fill({0, 0, 0}, {8, 8, 8}, Cell::free());
  EXPECT_NO_THROW(world.set({3 * 8, 0, 0}, Cell::occupied()));
  EXPECT_EQ(world.dense_brick_count(), 3);
}

TEST(MemoryBudget, ASceneOverTheLimitIsRefusedNamingItsFile) {
  const TestFolder folder;
  // A 10 m sphere at 1 cm in 2048^3 voxels: a 384 MiB brick table (16.8 M bricks of 24 bytes) fits a 512 MiB
  // limit, but its surface makes some 300,000 bricks dense (2 KiB each, 600 MiB more).
  const std::string path = folder.write("sphere.yaml",
                                 "resolution: 0.01\n"
                                 "bounds: {min: [0, 0, 0], max: [20.48, 20.48, 20.48]}\n"
                                 "objects:\n"
                                 "  - {sphere: {radius: 10}, pose: {position: [10.24, 10.24, 10.24]}, label: occupied}\n");
  const Budget budget(std::uint64_t(512) << 20);
  const InputError error = expect_input_error([&] { load_scene(path); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.field(), "memory");
  EXPECT_NE(error.expected().find("mixed bricks so far"), std::string::npos) << error.what();
}

TEST(MemoryBudget, AnOctomapIsEstimatedFromItsNodeCountBeforeLiboctomapBuildsTheTree) {
  const std::string path = std::string(VANTAGE_SOURCE_DIR) + "/assets/maps/building_stereo.bt";
  const Budget budget(std::uint64_t(1) << 20);  // the file alone is 232 KiB; its tree of ~100,000 nodes is more
  const InputError error = expect_input_error([&] { load_octomap(path); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.field(), "memory");
  EXPECT_NE(error.expected().find("nodes liboctomap builds"), std::string::npos) << error.what();
}

TEST(InputErrorMessage, ControlAndNonAsciiBytesAreShownEscapedInEveryPart) {
  const InputError error("scene.yaml", 3, std::string("ke\x01y\n", 5), std::string("va\0l", 4),
                         "one of a | b (found \x1b[31m\xff)");
  const std::string message = error.what();
  for (const char c : message) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << message;
  EXPECT_NE(message.find("field 'ke\\x01y\\x0a'"), std::string::npos) << message;
  EXPECT_NE(message.find("value 'va\\x00l'"), std::string::npos) << message;
  EXPECT_NE(message.find("(found \\x1b[31m\\xff)"), std::string::npos) << message;
  // The fields themselves keep the bytes, for callers that match on them.
  EXPECT_EQ(error.field(), std::string("ke\x01y\n", 5));
}

}  // namespace
}  // namespace vantage
