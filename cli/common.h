// Helpers shared by the subcommands: loading the inputs named by the common options, and choosing a backend.
#pragma once

#include "engine/evaluator.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vantage::cli {

// --world with an optional --bounds text ("" = none): a file (OctoMap, scene) or generated[:SEED], the synthetic
// 40 x 30 x 3 m storey at 5 cm of the benchmarks.
World load_world_option(const std::string& world_path, const std::string& bounds_text);

// The backend a command runs, and how.
struct BackendChoice {
  std::string name = "embree";
  BackendOptions options;
};

// --egl-device N and --require-gpu, into `options`. Their defaults come from the environment, read when `command`
// is the one being parsed (it takes the command's preparse_callback): VANTAGE_EGL_DEVICE (a device number >= 0)
// and VANTAGE_REQUIRE_GPU (0 or 1), parsed strictly, anything else being an InputError naming the variable and
// its value. A flag given on the command line wins over its variable (`--require-gpu=0` too).
void add_gl_options(CLI::App& command, BackendOptions& options);

// --max-memory SIZE ("8G", "500M", bytes): the process's memory budget (engine/memory_budget.h), set as the flag is
// parsed, so that the world read afterwards is held to it. Without the flag the budget is 3/4 of physical memory.
void add_memory_option(CLI::App& command);

// --backend, --threads (unless with_threads is false), --max-memory and the GL options above, into `choice`.
void add_backend_options(CLI::App& command, BackendChoice& choice, bool with_threads = true);

// Refuses an output that would overwrite an input or another output (InputError naming the output flag and the
// other one). Each entry is (flag, path); empty paths and names that are not files (generated:1) are skipped; two
// names of the same file (a link, ./x and x) count as the same.
void refuse_clobbering(const std::vector<std::pair<std::string, std::string>>& outputs,
                       const std::vector<std::pair<std::string, std::string>>& inputs);

// make_evaluator, with its errors attributed to the flags (--backend, --threads, --egl-device).
std::unique_ptr<Evaluator> make_backend(const BackendChoice& choice, const World& world);

}  // namespace vantage::cli
