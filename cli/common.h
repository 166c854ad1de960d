// Helpers shared by the subcommands: loading the inputs named by the common options.
#pragma once

#include "engine/evaluator.h"

#include <memory>
#include <string>

namespace vantage::cli {

// --world with an optional --bounds text ("" = none).
World load_world_option(const std::string& world_path, const std::string& bounds_text);

// make_evaluator, with its errors attributed to the --backend / --threads options.
std::unique_ptr<Evaluator> make_backend(const std::string& name, const World& world, int threads);

}  // namespace vantage::cli
