#include "cli/common.h"

#include "engine/error.h"
#include "engine/world_io.h"

#include <cstdlib>
#include <optional>

namespace vantage::cli {

World load_world_option(const std::string& world_path, const std::string& bounds_text) {
  std::optional<Eigen::AlignedBox3d> bounds;
  if (!bounds_text.empty()) bounds = parse_bounds(bounds_text, "--bounds");
  return load_world(world_path, bounds);
}

void add_gl_options(CLI::App& command) {
  command.add_option_function<int>(
      "--egl-device",
      [](int device) {
        if (device < 0) throw InputError("--egl-device", 0, "egl-device", std::to_string(device), "a device number >= 0");
        ::setenv("VANTAGE_EGL_DEVICE", std::to_string(device).c_str(), 1);
      },
      "EGL device for the egl backends (CUDA numbering where the driver tells it)");
  command.add_flag_callback("--require-gpu", [] { ::setenv("VANTAGE_REQUIRE_GPU", "1", 1); },
                            "egl backends: refuse a software renderer such as llvmpipe");
}

std::unique_ptr<Evaluator> make_backend(const std::string& name, const World& world, int threads) {
  try {
    return make_evaluator(name, world, threads);
  } catch (const InputError& error) {
    if (!error.file().empty()) throw;
    throw InputError("--" + error.field(), 0, error.field(), error.value(), error.expected());
  }
}

}  // namespace vantage::cli
