#include "cli/common.h"

#include "bench/bench_common.h"

#include "engine/error.h"
#include "engine/memory_budget.h"
#include "engine/world_io.h"


#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <optional>

namespace vantage::cli {

namespace {

// A device number as written on the command line or in VANTAGE_EGL_DEVICE: decimal digits only, within int.
int parse_device(const std::string& text, const std::string& source, const std::string& field) {
  int device = -1;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), device);
  if (text.empty() || status != std::errc() || end != text.data() + text.size() || device < 0)
    throw InputError(source, 0, field, text, "a device number >= 0");
  return device;
}

// The defaults of the GL options, from the environment.
void apply_gl_environment(BackendOptions& options) {
  if (const char* device = std::getenv("VANTAGE_EGL_DEVICE"))
    options.egl_device = parse_device(device, "environment", "VANTAGE_EGL_DEVICE");
  if (const char* require = std::getenv("VANTAGE_REQUIRE_GPU")) {
    const std::string text = require;
    if (text != "0" && text != "1")
      throw InputError("environment", 0, "VANTAGE_REQUIRE_GPU", text, "0 (allow a software renderer) or 1 (refuse one)");
    options.require_gpu = text == "1";
  }
}

}  // namespace

World load_world_option(const std::string& world_path, const std::string& bounds_text) {
  return bench::load_bench_world(world_path, bounds_text, "--world");
}

void add_gl_options(CLI::App& command, BackendOptions& options) {
  // Before the command's own arguments are parsed, so that a flag given overrides its variable.
  command.preparse_callback([&options](std::size_t) { apply_gl_environment(options); });
  command
      .add_option_function<std::string>(
          "--egl-device",
          [&options](const std::string& text) { options.egl_device = parse_device(text, "--egl-device", "egl-device"); },
          "GL backends: the EGL device (CUDA numbering where the driver tells it); default VANTAGE_EGL_DEVICE")
      ->type_name("INT");
  command.add_flag("--require-gpu", options.require_gpu,
                   "GL backends: refuse a software renderer such as llvmpipe; default VANTAGE_REQUIRE_GPU (0 or 1)");
}

void add_memory_option(CLI::App& command) {
  command.add_option_function<std::string>(
      "--max-memory",
      [](const std::string& text) { set_memory_budget({parse_byte_size(text, "--max-memory"), "--max-memory " + text}); },
      "Refuse a world, image size or batch estimated to need more memory than SIZE (e.g. 8G, 500M; default 3/4 "
      "of physical memory)");
}

void add_backend_options(CLI::App& command, BackendChoice& choice, bool with_threads) {
  std::string names;
  for (const std::string& name : backend_names()) names += (names.empty() ? "" : ", ") + name;
  command.add_option("--backend", choice.name, "Backend: " + names)->capture_default_str();
  if (with_threads)
    command.add_option("--threads", choice.options.threads, "Worker threads (0 = all cores)")->capture_default_str();
  add_gl_options(command, choice.options);
  add_memory_option(command);
}

namespace {

// The same file under two names: equivalent() where both exist, else the same normalised absolute path.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (std::filesystem::exists(a, error) && std::filesystem::exists(b, error))
    return std::filesystem::equivalent(a, b, error);
  return std::filesystem::weakly_canonical(a, error) == std::filesystem::weakly_canonical(b, error);
}

}  // namespace

void refuse_clobbering(const std::vector<std::pair<std::string, std::string>>& outputs,
                       const std::vector<std::pair<std::string, std::string>>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (path.empty()) continue;
    for (const auto& [input_flag, input] : inputs)
      if (!input.empty() && same_file(path, input))
        throw InputError(flag, 0, flag.substr(2), path, "an output file that is not the input " + input_flag);
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && same_file(path, outputs[j].second))
        throw InputError(flag, 0, flag.substr(2), path, "an output file other than " + outputs[j].first + "'s");
  }
}

std::unique_ptr<Evaluator> make_backend(const BackendChoice& choice, const World& world) {
  try {
    return make_evaluator(choice.name, world, choice.options);
  } catch (const InputError& error) {
    if (!error.file().empty()) throw;
    // The engine names its fields (threads, egl_device); the command line spells them as flags.
    std::string flag = error.field();
    for (char& c : flag)
      if (c == '_') c = '-';
    throw InputError("--" + flag, 0, flag, error.value(), error.expected());
  }
}

}  // namespace vantage::cli
