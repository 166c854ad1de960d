// `vantage bench`: end-to-end throughput and latency of each backend on one world, the same seeded poses for all.
//
// A cell is (threads, backend, image size, batch size). Each cell calls evaluate() on batches drawn in turn from
// one seeded pose pool, enough calls that a run lasts about --target-s, and reports the median views/s of
// --repeats runs (these machines are shared and noisy: the median resists a stray slow run), the median and 95th
// percentile latency of one call, and the process's peak memory. Slow backends (the reference traversal is the
// oracle, not a contender) are not given fewer poses by name: a cell whose single call is estimated to exceed
// --max-call-s is reported as skipped with that estimate, so the run stays short and nothing is dropped silently.
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/progress.h"

#include "bench/bench_common.h"
#include "engine/assets.h"
#include "engine/camera_io.h"
#include "engine/library_versions.h"
#include "engine/error.h"
#include "engine/output_file.h"
#include "engine/pose_sampling.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <thread>

namespace vantage::cli {
namespace {

struct BenchOptions {
  std::string world;  // empty: the built-in search room
  std::string camera, bounds, out, csv;
  std::vector<std::string> backends;
  std::vector<std::string> sizes{"160x120"};
  std::vector<int> batches{1, 16, 256};
  std::vector<int> threads{0};
  BackendOptions gl;  // --egl-device, --require-gpu, --compute-max-views
  int poses = 1000, repeats = 5;
  double target_s = 0.25, max_call_s = 5.0;
  std::uint64_t seed = 1;
  bool volumetric = false;
  bool progress = false;
  double min_height = 0.3, max_height = 1.8;
};

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

void run_bench(const BenchOptions& options) {
  if (options.poses < 1) throw InputError("--poses", 0, "poses", std::to_string(options.poses), "at least 1 pose");
  if (options.repeats < 1) throw InputError("--repeats", 0, "repeats", std::to_string(options.repeats), "at least 1");
  if (!(options.target_s > 0.0) || !std::isfinite(options.target_s))
    throw InputError("--target-s", 0, "target-s", std::to_string(options.target_s), "a positive number of seconds");
  if (!(options.max_call_s > 0.0) || !std::isfinite(options.max_call_s))
    throw InputError("--max-call-s", 0, "max-call-s", std::to_string(options.max_call_s), "a positive number of seconds");
  for (int batch : options.batches)
    if (batch < 1) throw InputError("--batches", 0, "batches", std::to_string(batch), "batch sizes of at least 1");
  for (int threads : options.threads)
    if (threads < 0) throw InputError("--threads", 0, "threads", std::to_string(threads), "0 (all cores) or more");
  refuse_clobbering({{"--out", options.out}, {"--csv", options.csv}}, {{"--world", options.world}, {"--camera", options.camera}});
  const Camera base = options.camera.empty() ? Camera{} : load_camera(options.camera);
  std::vector<Camera> cameras;
  for (const auto& size : options.sizes) cameras.push_back(bench::camera_of_size(base, size));
  const std::vector<std::string> known = backend_names();
  const std::vector<std::string> backends = options.backends.empty() ? known : options.backends;
  for (const auto& name : backends) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      make_backend({name, {}}, World({0, 0, 0}, 1.0, {1, 1, 1}));  // throws the registry's error naming the choices
    require_backend_for_camera(name, base, options.camera);  // a distorted camera: only the ray casters (--backends)
  }

  const double rss_before_world = bench::peak_rss_mib();
  const auto load_start = Clock::now();
  const World world = bench::load_bench_world(options.world, options.bounds, "--world");
  const double load_seconds = seconds_since(load_start);
  const double rss_world = bench::peak_rss_mib();
  PoseSampling sampling;
  sampling.min_height = options.min_height;
  sampling.max_height = options.max_height;
  sampling.max_tilt = 0.4;
  const std::vector<Pose> pool = sample_free_poses(world, options.poses, options.seed, sampling);
  EvaluateOptions evaluate_options;
  evaluate_options.volumetric = options.volumetric;

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::string label = bench::world_label(options.world);
  std::printf("machine: %s, %u hardware threads\n", cpu_model().c_str(), cores);
  std::printf("world: %s (%d x %d x %d = %.1f M voxels at %g m, %.1f MiB, loaded in %.2f s); pool of %d seeded "
              "poses (seed %llu); volumetric counts %s; median of %d runs of ~%.2f s per cell\n",
              label.c_str(), world.dims().x(), world.dims().y(), world.dims().z(), double(world.voxel_count()) * 1e-6,
              world.resolution(), double(world.memory_bytes()) / (1 << 20), load_seconds, options.poses,
              (unsigned long long)options.seed, options.volumetric ? "on" : "off", options.repeats, options.target_s);
  std::printf("%-12s %3s %-9s %5s %6s %12s %9s %10s %10s %8s %8s\n", "backend", "thr", "size", "batch", "views",
              "views/s", "Mrays/s", "lat p50 ms", "lat p95 ms", "build s", "peak MiB");

  nlohmann::json cells = nlohmann::json::array();
  std::string gl_renderer = "none (no GL backend in this run)";
  std::ostringstream csv;
  csv << "world,backend,threads,width,height,batch,views,views_per_s,mrays_per_s,latency_ms_p50,latency_ms_p95,"
         "build_s,peak_rss_mib,skipped\n";
  // One cell per backend, camera size and batch for each thread count (a backend that cannot start counts its
  // cells at once).
  const std::size_t cells_per_backend = cameras.size() * options.batches.size();
  const std::size_t total_cells = options.threads.size() * backends.size() * cells_per_backend;
  std::size_t cells_done = 0;
  ProgressLine progress("bench", "cells", total_cells, options.progress);
  const auto cell_done = [&](const std::string& what) {
    progress.update(++cells_done, what);
  };
  for (int threads : options.threads) {
    const int thread_count = threads > 0 ? threads : int(cores);
    for (const auto& name : backends) {
      const auto build_start = Clock::now();
      std::unique_ptr<Evaluator> evaluator;
      try {
        BackendChoice choice{name, options.gl};
        choice.options.threads = threads;
        evaluator = make_backend(choice, world);
        // Backends may build their acceleration structures on first use: count that as build time.
        evaluator->evaluate(cameras.front(), std::span<const Pose>(pool).first(1), evaluate_options);
      } catch (const std::exception& error) {
        // A backend this machine cannot run (no GPU, no display driver) is reported, never dropped silently.
        progress.clear();
        std::printf("%-12s %3d skipped: %s\n", name.c_str(), thread_count, error.what());
        std::fflush(stdout);
        cells.push_back({{"backend", name}, {"threads", thread_count}, {"skipped", error.what()}});
        csv << label << ',' << name << ',' << thread_count << ",,,,,,,,,,,\"" << error.what() << "\"\n";
        cells_done += cells_per_backend - 1;
        cell_done(name + " skipped");
        continue;
      }
      const double build_seconds = seconds_since(build_start);
      if (backend_renders_through_gl(name)) gl_renderer = evaluator->description();
      for (const Camera& camera : cameras)
        for (int batch : options.batches) {
          char size[32];
          std::snprintf(size, sizeof size, "%dx%d", camera.width, camera.height);
          nlohmann::json cell = {{"backend", name}, {"description", evaluator->description()},
                                 {"threads", thread_count}, {"width", camera.width}, {"height", camera.height},
                                 {"batch", batch}, {"build_s", build_seconds}};
          // Two calls of one pose estimate the cost of a view at this size (the first also warms up: it can be
          // much slower, so the faster of the two is taken).
          double probe = std::numeric_limits<double>::infinity();
          for (int k = 0; k < 2; ++k) {
            const auto probe_start = Clock::now();
            evaluator->evaluate(camera, std::span<const Pose>(pool).subspan(std::size_t(k) % pool.size(), 1),
                                evaluate_options);
            probe = std::min(probe, seconds_since(probe_start));
          }
          const double estimated_call = probe * batch;
          if (estimated_call > options.max_call_s) {
            char reason[128];
            std::snprintf(reason, sizeof reason, "one call estimated at %.1f s > --max-call-s %.1f", estimated_call,
                          options.max_call_s);
            progress.clear();
            std::printf("%-12s %3d %-9s %5d skipped: %s\n", name.c_str(), thread_count, size, batch, reason);
            std::fflush(stdout);
            cell_done(name + " " + size + " batch " + std::to_string(batch) + " skipped");
            cell["skipped"] = reason;
            cells.push_back(cell);
            csv << label << ',' << name << ',' << thread_count << ',' << camera.width << ',' << camera.height << ','
                << batch << ",,,,,,,," << reason << '\n';
            continue;
          }
          const int calls = std::clamp(int(std::ceil(options.target_s / std::max(estimated_call, 1e-9))), 1, 10000);
          std::vector<Pose> poses;
          poses.reserve(std::size_t(calls) * std::size_t(batch));
          for (std::size_t k = 0; k < std::size_t(calls) * std::size_t(batch); ++k) poses.push_back(pool[k % pool.size()]);
          std::vector<double> rates, latencies;
          // Large cells get fewer runs so that no cell takes much longer than --max-call-s; the count is recorded.
          const int repeats =
              std::clamp(int(options.max_call_s / std::max(estimated_call * calls, 1e-9)), 1, options.repeats);
          for (int run = 0; run < repeats; ++run) {
            const auto start = Clock::now();
            for (int call = 0; call < calls; ++call) {
              const auto call_start = Clock::now();
              evaluator->evaluate(camera, std::span<const Pose>(poses).subspan(std::size_t(call) * batch, batch),
                                  evaluate_options);
              latencies.push_back(seconds_since(call_start));
            }
            rates.push_back(double(poses.size()) / seconds_since(start));
          }
          const double views = bench::median(rates);
          const double mrays = views * double(camera.pixel_count()) * 1e-6;
          const double p50 = bench::median(latencies) * 1e3, p95 = bench::percentile(latencies, 0.95) * 1e3;
          const double rss = bench::peak_rss_mib();
          progress.clear();
          std::printf("%-12s %3d %-9s %5d %6zu %12.1f %9.1f %10.3f %10.3f %8.3f %8.1f\n", name.c_str(), thread_count,
                      size, batch, poses.size(), views, mrays, p50, p95, build_seconds, rss);
          std::fflush(stdout);
          cell_done(name + " " + size + " batch " + std::to_string(batch));
          cell.update({{"views", poses.size()}, {"calls", calls}, {"repeats", repeats}, {"views_per_s_median", views},
                       {"views_per_s_runs", rates}, {"mrays_per_s", mrays}, {"latency_ms_p50", p50},
                       {"latency_ms_p95", p95}, {"peak_rss_mib", rss}});
          cells.push_back(cell);
          csv << label << ',' << name << ',' << thread_count << ',' << camera.width << ',' << camera.height << ','
              << batch << ',' << poses.size() << ',' << views << ',' << mrays << ',' << p50 << ',' << p95 << ','
              << build_seconds << ',' << rss << ",\n";
        }
    }
  }
  if (!options.out.empty()) {
    const nlohmann::json document = {
        {"machine", {{"cpu", cpu_model()}, {"hardware_threads", cores}, {"gl_renderer", gl_renderer}}},
        {"world", {{"name", label}, {"path", options.world},
                   {"dims", {world.dims().x(), world.dims().y(), world.dims().z()}},
                   {"voxels", world.voxel_count()}, {"resolution", world.resolution()},
                   {"memory_mib", double(world.memory_bytes()) / (1 << 20)}, {"load_s", load_seconds},
                   {"peak_rss_growth_mib", rss_world - rss_before_world}}},
        {"poses", options.poses}, {"seed", options.seed}, {"volumetric", options.volumetric},
        {"repeats", options.repeats}, {"target_s", options.target_s}, {"cells", cells}};
    write_file_atomically(options.out, document.dump(2) + "\n");
  }
  if (!options.csv.empty()) write_file_atomically(options.csv, csv.str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "Views/s of each backend on one world, same seeded poses for all");
  bench->add_option("--world", options->world,
                    "World: OctoMap (.bt, .ot), scene (.yaml), or generated[:SEED] (40x30x3 m map at 5 cm); default "
                    "the built-in search room, scenes/search_room.yaml of the assets");
  bench->add_option("--camera", options->camera, "Camera calibration; default 160x120, fx = fy = 140");
  bench->add_option("--bounds", options->bounds, "Region of an OctoMap to load: xmin,ymin,zmin,xmax,ymax,zmax");
  bench->add_option("--backends", options->backends, "Backends to measure (default: all)")->delimiter(',');
  add_gl_options(*bench, options->gl);
  add_memory_option(*bench);
  bench->add_option("--compute-max-views", options->gl.compute_max_views,
                    "egl-compute: views per dispatch at most, for tuning (0 = the backend's own cap)")
      ->capture_default_str();
  bench->add_option("--sizes", options->sizes, "Image sizes, WIDTHxHEIGHT")->delimiter(',')->capture_default_str();
  bench->add_option("--batches", options->batches, "Poses per evaluate() call")->delimiter(',')->capture_default_str();
  bench->add_option("--threads", options->threads, "Worker thread counts to measure (0 = all cores)")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--poses", options->poses, "Size of the seeded pose pool (free space)")->capture_default_str();
  bench->add_option("--repeats", options->repeats, "Runs per cell; the median is reported")->capture_default_str();
  bench->add_option("--target-s", options->target_s, "Approximate seconds per run of a cell")->capture_default_str();
  bench->add_option("--max-call-s", options->max_call_s, "Skip (and report) cells whose one call would take longer")
      ->capture_default_str();
  bench->add_option("--seed", options->seed, "Seed of the pose sampler")->capture_default_str();
  bench->add_option("--min-height", options->min_height, "Lowest camera height (m)")->capture_default_str();
  bench->add_option("--max-height", options->max_height, "Highest camera height (m)")->capture_default_str();
  bench->add_flag("--volumetric", options->volumetric, "Also compute unknown_voxels and weighted_sum");
  add_progress_flag(*bench, options->progress);
  bench->add_option("--out", options->out, "Write the results as JSON to this file");
  bench->add_option("--csv", options->csv, "Write the results as CSV to this file");
  bench->callback([options] {
    if (options->world.empty()) options->world = asset_path("scenes/search_room.yaml").string();
    run_bench(*options);
  });
}

}  // namespace vantage::cli
