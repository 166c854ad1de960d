// `vantage bench`: end-to-end throughput of each backend on one world, the same seeded poses for all.
//
// Each (backend, image size, batch size) cell scores the pose set `--repeats` times and reports the median
// views/s (these machines are shared and noisy: the median resists a stray slow run) with the spread beside it.
// The reference traversal is the oracle, not a contender: it gets a smaller pose set (--reference-poses) so a
// run stays short; views/s is a rate, so the cells remain comparable.
#include "cli/commands.h"
#include "cli/common.h"

#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/output_file.h"
#include "engine/pose_sampling.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace vantage::cli {
namespace {

struct BenchOptions {
  std::string world = VANTAGE_ASSETS_DIR "/scenes/search_room.yaml";
  std::string camera, bounds, out;
  std::vector<std::string> backends;
  std::vector<std::string> sizes{"160x120"};
  std::vector<int> batches{1, 16, 256};
  int poses = 1000, reference_poses = 50, repeats = 5, threads = 0;
  std::uint64_t seed = 1;
  bool volumetric = false;
  double min_height = 0.3, max_height = 1.8;
};

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown CPU";
}

// "WxH" → a camera of that size with the field of view of `base` (focal lengths scale with the width).
Camera camera_of_size(const Camera& base, const std::string& size) {
  int width = 0, height = 0;
  char x = 0, rest = 0;
  std::istringstream in(size);
  if (!(in >> width >> x >> height) || x != 'x' || in >> rest || width <= 0 || height <= 0)
    throw InputError("--sizes", 0, "sizes", size, "image sizes written WIDTHxHEIGHT, e.g. 160x120");
  Camera camera = base;
  const double scale = double(width) / base.width;
  camera.width = width;
  camera.height = height;
  camera.fx = base.fx * scale;
  camera.fy = base.fy * scale;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  camera.validate("--sizes");
  return camera;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

void run_bench(const BenchOptions& options) {
  if (options.poses < 1) throw InputError("--poses", 0, "poses", std::to_string(options.poses), "at least 1 pose");
  if (options.reference_poses < 1)
    throw InputError("--reference-poses", 0, "reference-poses", std::to_string(options.reference_poses), "at least 1");
  if (options.repeats < 1) throw InputError("--repeats", 0, "repeats", std::to_string(options.repeats), "at least 1");
  for (int batch : options.batches)
    if (batch < 1) throw InputError("--batches", 0, "batches", std::to_string(batch), "batch sizes of at least 1");
  const Camera base = options.camera.empty() ? Camera{} : load_camera(options.camera);
  std::vector<Camera> cameras;
  for (const auto& size : options.sizes) cameras.push_back(camera_of_size(base, size));
  const std::vector<std::string> backends = options.backends.empty() ? backend_names() : options.backends;

  const auto load_start = std::chrono::steady_clock::now();
  const World world = load_world_option(options.world, options.bounds);
  const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
  PoseSampling sampling;
  sampling.min_height = options.min_height;
  sampling.max_height = options.max_height;
  sampling.max_tilt = 0.4;
  const std::vector<Pose> all_poses = sample_free_poses(world, options.poses, options.seed, sampling);
  EvaluateOptions evaluate_options;
  evaluate_options.volumetric = options.volumetric;

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::printf("machine: %s, %u hardware threads; backend threads: %s\n", cpu_model().c_str(), cores,
              options.threads ? std::to_string(options.threads).c_str() : "all");
  std::printf("world: %s (%d x %d x %d voxels at %g m, loaded in %.2f s); %d seeded poses (seed %llu); "
              "volumetric counts %s; median of %d runs\n",
              options.world.c_str(), world.dims().x(), world.dims().y(), world.dims().z(), world.resolution(),
              load_seconds, options.poses, (unsigned long long)options.seed, options.volumetric ? "on" : "off",
              options.repeats);
  std::printf("%-10s %-9s %6s %6s %14s %10s %22s %9s\n", "backend", "size", "batch", "poses", "views/s", "Mrays/s",
              "views/s min..max", "build s");

  nlohmann::json cells = nlohmann::json::array();
  for (const auto& name : backends) {
    const auto build_start = std::chrono::steady_clock::now();
    auto evaluator = make_backend(name, world, options.threads);
    // Backends may build their acceleration structures on first use: count that as build time.
    evaluator->evaluate(cameras.front(), std::span<const Pose>(all_poses).first(1), evaluate_options);
    const double build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
    const std::size_t pose_count = std::size_t(name == "reference" ? std::min(options.reference_poses, options.poses)
                                                                   : options.poses);
    const std::span<const Pose> poses = std::span<const Pose>(all_poses).first(pose_count);
    for (const Camera& camera : cameras)
      for (int batch : options.batches) {
        std::vector<double> rates;
        for (int run = 0; run < options.repeats; ++run) {
          const auto start = std::chrono::steady_clock::now();
          for (std::size_t first = 0; first < poses.size(); first += std::size_t(batch))
            evaluator->evaluate(camera, poses.subspan(first, std::min(std::size_t(batch), poses.size() - first)),
                                evaluate_options);
          const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          rates.push_back(double(poses.size()) / seconds);
        }
        const double views = median(rates);
        const double mrays = views * double(camera.pixel_count()) * 1e-6;
        const auto [slowest, fastest] = std::minmax_element(rates.begin(), rates.end());
        char size[32], spread[64];
        std::snprintf(size, sizeof size, "%dx%d", camera.width, camera.height);
        std::snprintf(spread, sizeof spread, "%.0f..%.0f", *slowest, *fastest);
        std::printf("%-10s %-9s %6d %6zu %14.0f %10.1f %22s %9.3f\n", name.c_str(), size, batch, poses.size(), views,
                    mrays, spread, build_seconds);
        std::fflush(stdout);
        cells.push_back({{"backend", name}, {"description", evaluator->description()}, {"width", camera.width},
                         {"height", camera.height}, {"batch", batch}, {"poses", poses.size()},
                         {"views_per_s_median", views}, {"views_per_s_runs", rates}, {"mrays_per_s", mrays},
                         {"build_s", build_seconds}});
      }
  }
  if (!options.out.empty()) {
    const nlohmann::json document = {
        {"machine", {{"cpu", cpu_model()}, {"hardware_threads", cores}, {"threads", options.threads}}},
        {"world", {{"path", options.world}, {"dims", {world.dims().x(), world.dims().y(), world.dims().z()}},
                   {"resolution", world.resolution()}, {"load_s", load_seconds}}},
        {"poses", options.poses}, {"seed", options.seed}, {"volumetric", options.volumetric},
        {"repeats", options.repeats}, {"cells", cells}};
    write_file_atomically(options.out, document.dump(2) + "\n");
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "Views/s of each backend on one world, same seeded poses for all");
  bench->add_option("--world", options->world, "World: OctoMap (.bt, .ot) or scene (.yaml)")->capture_default_str();
  bench->add_option("--camera", options->camera, "Camera calibration; default 160x120, fx = fy = 140");
  bench->add_option("--bounds", options->bounds, "Region of an OctoMap to load: xmin,ymin,zmin,xmax,ymax,zmax");
  bench->add_option("--backends", options->backends, "Backends to measure (default: all)")->delimiter(',');
  bench->add_option("--sizes", options->sizes, "Image sizes, WIDTHxHEIGHT")->delimiter(',')->capture_default_str();
  bench->add_option("--batches", options->batches, "Poses per evaluate() call")->delimiter(',')->capture_default_str();
  bench->add_option("--poses", options->poses, "Seeded random poses in free space")->capture_default_str();
  bench->add_option("--reference-poses", options->reference_poses, "Poses for the slow reference backend")
      ->capture_default_str();
  bench->add_option("--repeats", options->repeats, "Runs per cell; the median is reported")->capture_default_str();
  bench->add_option("--threads", options->threads, "Worker threads (0 = all cores)")->capture_default_str();
  bench->add_option("--seed", options->seed, "Seed of the pose sampler")->capture_default_str();
  bench->add_option("--min-height", options->min_height, "Lowest camera height (m)")->capture_default_str();
  bench->add_option("--max-height", options->max_height, "Highest camera height (m)")->capture_default_str();
  bench->add_flag("--volumetric", options->volumetric, "Also compute unknown_voxels and weighted_sum");
  bench->add_option("--out", options->out, "Write the results as JSON to this file");
  bench->callback([options] { run_bench(*options); });
}

}  // namespace vantage::cli
