// `vantage info`: version, where the shipped assets are, backends, threads, library versions.
#include "cli/commands.h"
#include "cli/common.h"

#include "engine/assets.h"
#include "engine/evaluator.h"
#include "engine/library_versions.h"

#include <CLI/Version.hpp>

#include <iostream>
#include <memory>
#include <thread>

namespace vantage::cli {

namespace {

void run_info(const BackendOptions& gl) {
  std::cout << "vantage " << VANTAGE_VERSION << "\n";
  try {
    std::cout << "assets: " << assets_directory().string() << "\n";
  } catch (const std::exception& error) {
    std::cout << "assets: not found (" << error.what() << ")\n";
  }
  std::cout << "threads: " << std::thread::hardware_concurrency() << " (hardware concurrency)\n";
  std::cout << "backends:\n";
  // A backend describes itself once it is built, so build each on a tiny empty world, with the GL options given.
  const World tiny_world(Eigen::Vector3d::Zero(), 0.1, Eigen::Vector3i(8, 8, 8));
  BackendChoice choice{"", gl};
  choice.options.threads = 1;
  for (const auto& name : backend_names()) {
    try {
      choice.name = name;
      const auto evaluator = make_backend(choice, tiny_world);
      std::cout << "  " << name << ": " << evaluator->description() << "\n";
    } catch (const std::exception& error) {
      std::cout << "  " << name << ": unavailable (" << error.what() << ")\n";
    }
  }
  std::cout << "libraries:\n";
  for (const auto& [library, version] : library_versions()) std::cout << "  " << library << " " << version << "\n";
  std::cout << "  CLI11 " << CLI11_VERSION << "\n";
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto gl = std::make_shared<BackendOptions>();
  CLI::App* info = app.add_subcommand("info", "Version, backends, threads and library versions");
  add_gl_options(*info, *gl);
  info->callback([gl] { run_info(*gl); });
}

}  // namespace vantage::cli
