// libFuzzer target: the camera reader (camera_info YAML, or a stereo calibration file whose left camera is used),
// both ways `vantage` reads a camera file (see tests/fuzz/fuzz_input.h for what counts as a finding).
#include "tests/fuzz/fuzz_input.h"

#include "engine/camera_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vantage::fuzz::write_input(data, size, "input.yaml");
  vantage::fuzz::expect_answer_or_input_error(path, [&] { vantage::load_camera(path); });
  vantage::fuzz::expect_answer_or_input_error(path, [&] { vantage::load_stereo_calibration_record_if_stereo(path); });
  return 0;
}
