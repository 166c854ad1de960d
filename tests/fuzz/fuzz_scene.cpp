// libFuzzer target: the scene reader (YAML boxes, cylinders, spheres, meshes; voxelised) (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "engine/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vantage::fuzz::write_input(data, size, "input.yaml");
  vantage::fuzz::expect_answer_or_input_error(path, [&] { vantage::load_scene(path); });
  return 0;
}
