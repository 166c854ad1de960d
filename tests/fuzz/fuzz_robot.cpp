// libFuzzer target: the robot description reader (YAML: stereo heads, depth sensors, head joints) (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "robots/robot_description.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vantage::fuzz::write_input(data, size, "input.yaml");
  vantage::fuzz::expect_answer_or_input_error(path, [&] { vantage::robots::load_robot(path); });
  return 0;
}
