#include "cli/common.h"

#include "engine/error.h"
#include "engine/world_io.h"

#include <optional>

namespace vantage::cli {

World load_world_option(const std::string& world_path, const std::string& bounds_text) {
  std::optional<Eigen::AlignedBox3d> bounds;
  if (!bounds_text.empty()) bounds = parse_bounds(bounds_text, "--bounds");
  return load_world(world_path, bounds);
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
