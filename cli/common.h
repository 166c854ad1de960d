// Helpers shared by the subcommands: loading the inputs named by the common options.
#pragma once

#include "engine/evaluator.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace vantage::cli {

// --world with an optional --bounds text ("" = none).
World load_world_option(const std::string& world_path, const std::string& bounds_text);

// --egl-device N and --require-gpu for the egl backends. They set VANTAGE_EGL_DEVICE / VANTAGE_REQUIRE_GPU for
// this process, the variables the EGL context reads, so every way of choosing a device behaves the same.
void add_gl_options(CLI::App& command);

// make_evaluator, with its errors attributed to the --backend / --threads options.
std::unique_ptr<Evaluator> make_backend(const std::string& name, const World& world, int threads);

}  // namespace vantage::cli
