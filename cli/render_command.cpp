// `vantage render`: one view as PNGs (false-colour labels with legend, optional depth, raw labels and the grey
// image of the surfaces' textures).
#include "cli/commands.h"
#include "cli/common.h"

#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/world_io.h"
#include "engine/image_io.h"
#include "engine/output_file.h"
#include "engine/pose_io.h"
#include "engine/surface_texture.h"

#include <iostream>
#include <memory>

namespace vantage::cli {

namespace {

// The colour-mapped preview written beside a --depth PNG: depth.png → depth.preview.png.
std::string depth_preview_path(const std::string& depth) {
  const std::size_t dot = depth.rfind('.'), slash = depth.rfind('/');
  const bool has_extension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return has_extension ? depth.substr(0, dot) + ".preview" + depth.substr(dot) : depth + ".preview.png";
}

struct RenderOptions {
  std::string world, camera, pose, out, depth, labels, grey, bounds;
  BackendChoice backend;
};

void require_png(const std::string& path, const std::string& option) {
  if (!path.empty() && lower_case_extension(path) != ".png")
    throw InputError(option, 0, option.substr(2), path, "a file name ending in .png");
}

void run_render(const RenderOptions& options) {
  require_png(options.out, "--out");
  require_png(options.depth, "--depth");
  require_png(options.labels, "--labels");
  require_png(options.grey, "--grey");
  refuse_clobbering({{"--out", options.out}, {"--depth", options.depth},
                     {"--depth", options.depth.empty() ? "" : depth_preview_path(options.depth)},
                     {"--labels", options.labels}, {"--grey", options.grey}},
                    {{"--world", options.world}, {"--camera", options.camera}});
  const Pose pose = parse_pose(options.pose, "--pose");
  const Camera camera = load_camera(options.camera);
  require_backend_for_camera(options.backend.name, camera, options.camera);
  const World world = load_world_option(options.world, options.bounds);
  const auto evaluator = make_backend(options.backend, world);
  LabelImage image;
  try {
    image = evaluator->render(camera, pose);
  } catch (const InputError& error) {
    // The backend cannot know the pose came from --pose.
    throw in_file(error, "--pose");
  }

  // All images are encoded before any is written, and written together, so a failure leaves none behind.
  std::vector<std::pair<std::string, std::string>> files = {
      {options.out, encode_label_png(image, LabelShading{camera, pose})}};
  std::int64_t unrepresentable_depth_px = 0;
  if (!options.depth.empty()) {
    DepthPng depth = encode_depth_png(image);
    unrepresentable_depth_px = depth.unrepresentable_px;
    files.emplace_back(options.depth, std::move(depth.bytes));
    files.emplace_back(depth_preview_path(options.depth), encode_depth_preview_png(image));
  }
  if (!options.labels.empty()) files.emplace_back(options.labels, encode_raw_label_png(image));
  if (!options.grey.empty()) {
    const GreyImage grey = shade_texture(world, camera, pose, image);
    files.emplace_back(options.grey, encode_grey_png(grey.width, grey.height, grey.pixels));
  }
  write_files_atomically(files);
  if (unrepresentable_depth_px > 0)
    std::cerr << unrepresentable_depth_warning(unrepresentable_depth_px, options.depth) << '\n';
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* render = app.add_subcommand("render", "Render one view to PNG");
  render->add_option("--world", options->world, "World: OctoMap (.bt, .ot), scene (.yaml) or generated[:SEED] (40x30x3 m map at 5 cm)")->required();
  render->add_option("--camera", options->camera, "Camera calibration (ROS camera_info YAML)")->required();
  render->add_option("--pose", options->pose, "x,y,z,qw,qx,qy,qz or x,y,z,pan_deg,tilt_deg[,roll_deg]")->required();
  render->add_option("--out", options->out, "False-colour label image with legend (.png)")->required();
  render->add_option("--depth", options->depth, "16-bit depth image in millimetres, 0 = no hit (.png); a colour-mapped preview with a colour bar goes beside it (NAME.preview.png)");
  render->add_option("--labels", options->labels, "Raw labels: R = class, G = id >> 8, B = id & 255 (.png)");
  render->add_option("--grey", options->grey,
                     "8-bit grey image of the surfaces' textures, as a stereo camera would see them (.png)");
  add_backend_options(*render, options->backend);
  render->add_option("--bounds", options->bounds, "Region of an OctoMap to load: xmin,ymin,zmin,xmax,ymax,zmax");
  render->callback([options] { run_render(*options); });
}

}  // namespace vantage::cli
