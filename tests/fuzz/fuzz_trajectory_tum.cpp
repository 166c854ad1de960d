// libFuzzer target: the TUM trajectory reader (stamp x y z qx qy qz qw) (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "engine/pose_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vantage::fuzz::write_input(data, size, "input.txt");
  vantage::fuzz::expect_answer_or_input_error(path, [&] { vantage::load_tum_trajectory(path); });
  return 0;
}
