// libFuzzer target: the landmark file beside an OctoMap (MAP.landmarks.csv, engine/octomap_io.h), read with a fixed
// small map that has occupied, free and unknown voxels (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "engine/octomap_io.h"
#include "engine/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The map is written once; the fuzzer's bytes become the landmark file beside it.
  static const std::string map = [] {
    const std::string path = vantage::fuzz::write_input(nullptr, 0, "map.bt");
    vantage::World world({0, 0, 0}, 0.1, {8, 8, 8}, vantage::Cell::unknown());
    world.fill({0, 0, 0}, {8, 8, 4}, vantage::Cell::free());
    world.fill({0, 0, 0}, {8, 8, 1}, vantage::Cell::occupied());
    world.fill({2, 2, 1}, {4, 4, 3}, vantage::Cell::occupied());
    vantage::save_octomap(world, path);
    return path;
  }();
  vantage::fuzz::write_input(data, size, "map.bt.landmarks.csv");
  vantage::fuzz::expect_answer_or_input_error(vantage::landmark_file_of(map), [&] { vantage::load_octomap(map); });
  return 0;
}
