// `vantage convert WORLD --out map.bt|map.ot`: a world (a scene, or another OctoMap) written as an OctoMap that
// OctoMap's own tools and Vantage both read, landmark ids kept beside it (engine/octomap_io.h).
#include "cli/commands.h"
#include "cli/common.h"

#include "engine/error.h"
#include "engine/octomap_io.h"
#include "engine/world_io.h"

#include <array>
#include <cstdint>
#include <iostream>
#include <map>
#include <memory>
#include <string>

namespace vantage::cli {

namespace {

struct ConvertOptions {
  std::string world, out, bounds;
};

void run_convert(const ConvertOptions& options) {
  const std::string extension = lower_case_extension(options.out);
  if (extension != ".bt" && extension != ".ot")
    throw InputError("--out", 0, "out", options.out, "an OctoMap file name ending in .bt (binary) or .ot (full)");
  refuse_clobbering({{"--out", options.out}, {"--out", landmark_file_of(options.out)}}, {{"WORLD", options.world}});
  const World world = load_world_option(options.world, options.bounds);
  // What the file will hold, per label, so that the user sees the conversion kept what the scene had.
  std::array<std::uint64_t, 4> voxels{};
  std::map<std::uint16_t, std::uint64_t> landmark_voxels;
  const Eigen::Vector3i dims = world.dims();
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const Cell cell = world.at({x, y, z});
        ++voxels[std::size_t(cell.label)];
        if (cell.label == Label::landmark) ++landmark_voxels[cell.landmark_id];
      }
  save_octomap(world, options.out);
  const std::uint64_t landmarks = voxels[std::size_t(Label::landmark)];
  std::cout << "wrote " << options.out << ": " << dims.x() << " x " << dims.y() << " x " << dims.z() << " voxels at "
            << world.resolution() << " m; " << voxels[std::size_t(Label::occupied)] + landmarks << " occupied ("
            << landmarks << " of them landmarks), " << voxels[std::size_t(Label::free)] << " free, "
            << voxels[std::size_t(Label::unknown)] << " unknown (left unobserved in the tree)\n";
  if (!landmark_voxels.empty()) {
    std::cout << "wrote " << landmark_file_of(options.out) << ": the " << landmarks << " landmark voxels, "
              << landmark_voxels.size() << " ids (id: voxels)";
    constexpr std::size_t kListed = 12;
    std::size_t listed = 0;
    for (const auto& [id, count] : landmark_voxels) {
      if (listed++ == kListed) {
        std::cout << " and " << landmark_voxels.size() - kListed << " more";
        break;
      }
      std::cout << (listed == 1 ? " " : ", ") << id << ": " << count;
    }
    std::cout << "\n";
  }
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* convert = app.add_subcommand(
      "convert", "Write a world (scene .yaml or OctoMap) as an OctoMap .bt or .ot; landmark ids go to OUT.landmarks.csv, "
                 "which Vantage reads back with the map");
  convert->add_option("WORLD", options->world, "The world: a scene (.yaml) or an OctoMap (.bt, .ot)")->required();
  convert->add_option("--out", options->out, "The OctoMap to write (.bt or .ot)")->required();
  convert->add_option("--bounds", options->bounds,
                      "xmin,ymin,zmin,xmax,ymax,zmax (m): the region of an OctoMap WORLD to convert");
  convert->callback([options] { run_convert(*options); });
}

}  // namespace vantage::cli
