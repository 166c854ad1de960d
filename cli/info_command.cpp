// `vantage info`: version, backends, threads, library versions.
#include "cli/commands.h"

#include "engine/evaluator.h"
#include "engine/library_versions.h"

#include <CLI/Version.hpp>

#include <iostream>
#include <thread>

namespace vantage::cli {

namespace {

void run_info() {
  std::cout << "vantage " << VANTAGE_VERSION << "\n";
  std::cout << "threads: " << std::thread::hardware_concurrency() << " (hardware concurrency)\n";
  std::cout << "backends:\n";
  // A backend describes itself once it is built, so build each on a tiny empty world.
  const World tiny_world(Eigen::Vector3d::Zero(), 0.1, Eigen::Vector3i(8, 8, 8));
  for (const auto& name : backend_names()) {
    try {
      const auto evaluator = make_evaluator(name, tiny_world, 1);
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
  CLI::App* info = app.add_subcommand("info", "Version, backends, threads and library versions");
  info->callback(run_info);
}

}  // namespace vantage::cli
