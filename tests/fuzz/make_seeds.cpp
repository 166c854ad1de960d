// Writes the seed inputs of the OctoMap fuzz targets that no asset provides: small maps of both formats (.bt
// occupancy bits, .ot log-odds), from save_octomap, so that the fuzzer starts from well-formed trees.
//   vantage_fuzz_seeds FOLDER   writes FOLDER/octomap_bt/*.bt, FOLDER/octomap_ot/*.ot and, for the landmark file
//   beside a map, FOLDER/octomap_landmarks/*.csv
#include "engine/octomap_io.h"
#include "engine/world.h"

#include <cstdio>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vantage_fuzz_seeds FOLDER\n");
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::filesystem::create_directories(folder / "octomap_bt");
  std::filesystem::create_directories(folder / "octomap_ot");
  std::filesystem::create_directories(folder / "octomap_landmarks");
  using vantage::Cell;
  // Worlds of a few bricks with every kind of cell: free, occupied, unknown (left out of the tree) and a mix
  // that forces inner nodes with mixed children.
  for (int size : {2, 5, 9}) {
    vantage::World world({0, 0, 0}, 0.1, {size, size, size});
    world.fill({0, 0, 0}, {size, size, size}, Cell::free());
    world.fill({0, 0, 0}, {size, size, 1}, Cell::occupied());
    if (size > 2) world.fill({1, 1, 1}, {size - 1, 2, size - 1}, Cell::unknown());
    world.set({size - 1, size - 1, size - 1}, Cell::occupied());
    const std::string stem = "cube" + std::to_string(size);
    vantage::save_octomap(world, (folder / "octomap_bt" / (stem + ".bt")).string());
    vantage::save_octomap(world, (folder / "octomap_ot" / (stem + ".ot")).string());
  }
  // Landmark files as save_octomap writes them, for the map of fuzz_octomap_landmarks.cpp (landmarks on its floor
  // and its block).
  vantage::World world({0, 0, 0}, 0.1, {8, 8, 8}, Cell::unknown());
  world.fill({0, 0, 0}, {8, 8, 4}, Cell::free());
  world.fill({0, 0, 0}, {8, 8, 1}, Cell::occupied());
  world.fill({2, 2, 1}, {4, 4, 3}, Cell::landmark(7));
  world.set({6, 6, 0}, Cell::landmark(65535));
  const std::filesystem::path map = folder / "octomap_landmarks" / "map.bt";
  vantage::save_octomap(world, map.string());
  std::filesystem::rename(vantage::landmark_file_of(map.string()), folder / "octomap_landmarks" / "landmarks.csv");
  std::filesystem::remove(map);
  return 0;
}
