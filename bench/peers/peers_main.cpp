// vantage_bench_peers: the tools planners use today beside Vantage, on the same world, poses and camera, in one
// run. Per (threads, image size) cell it scores the first N seeded poses three ways — Vantage's backend (default
// embree, the best CPU backend), OctoMap per-pixel castRay, Open3D's RaycastingScene on the face mesh — and prints
// each peer's views/s, Vantage's speed ratio over it, and how well the peer's counts agree with Vantage's:
// the share of views whose counts are identical and the share of pixels that are not in dispute (1 − Σ|Δcount|/2
// over classes and views, divided by all pixels).
// Every tool is measured the same way (measure_rate): one untimed warm-up pass over the cell's poses (Open3D builds
// its BVH lazily inside the first CastRays; Vantage builds its scene and bounds), then at least `--repeats` timed
// passes (more while they have run under 0.2 s), the median pass's views/s, with the cell's thread count for every
// tool. Vantage is timed twice: one pose per call,
// as the peers are called, and the whole pass as one batch.
// Usage: vantage_bench_peers --world W [--sizes 64x48,160x120] [--threads 1,0] [--poses 64] [--budget-s 4]
//        [--repeats 3] [--backend embree] [--seed 1] [--out F.json] [--csv F.csv]
#include "bench/bench_common.h"
#include "engine/assets.h"
#include "engine/library_versions.h"
#include "bench/peers/octomap_peer.h"
#include "bench/peers/open3d_peer.h"

#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/pose_sampling.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace vantage {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Options {
  std::string world, bounds, out, csv, backend = "embree";  // world empty: the built-in search room
  std::vector<std::string> sizes{"64x48", "160x120"};
  std::vector<int> threads{1, 0};
  int poses = 64;
  int repeats = 3;
  double budget_s = 4.0;
  std::uint64_t seed = 1;
};

struct Agreement {
  std::uint64_t views = 0, identical_views = 0, pixels = 0, disputed = 0;
  void add(const ViewCounts& peer, const ViewCounts& vantage, std::uint64_t pixel_count) {
    const ViewCounts v = peers::as_castray_classes(vantage), p = peers::as_castray_classes(peer);
    auto gap = [](std::uint64_t a, std::uint64_t b) { return a > b ? a - b : b - a; };
    const std::uint64_t d = gap(v.unknown_px, p.unknown_px) + gap(v.occupied_px, p.occupied_px) +
                            gap(v.background_px, p.background_px) + gap(v.out_of_range_px, p.out_of_range_px);
    ++views;
    identical_views += d == 0 && v.status == p.status;
    pixels += pixel_count;
    disputed += (d + 1) / 2;
  }
  double pixel_agreement() const { return pixels ? 1.0 - double(disputed) / double(pixels) : std::nan(""); }
  double view_agreement() const { return views ? double(identical_views) / double(views) : std::nan(""); }
};

// Views/s of scoring `poses` with `pass` (which scores them all and returns the counts): one untimed warm-up pass,
// then timed passes, at least `repeats` of them and on until they have run 0.2 s (at most 200), the median pass.
// `counts` gets the last pass's counts.
double measure_rate(const std::function<std::vector<ViewCounts>(std::span<const Pose>)>& pass, std::span<const Pose> poses,
                    int repeats, std::vector<ViewCounts>& counts) {
  counts = pass(poses);
  std::vector<double> rates;
  const auto first = Clock::now();
  while (int(rates.size()) < repeats || (seconds_since(first) < 0.2 && rates.size() < 200)) {
    const auto start = Clock::now();
    counts = pass(poses);
    rates.push_back(double(poses.size()) / seconds_since(start));
  }
  return bench::median(rates);
}

// A pass that scores the poses one at a time with `score`.
std::function<std::vector<ViewCounts>(std::span<const Pose>)> one_at_a_time(std::function<ViewCounts(const Pose&)> score) {
  return [score = std::move(score)](std::span<const Pose> poses) {
    std::vector<ViewCounts> counts;
    for (const Pose& pose : poses) counts.push_back(score(pose));
    return counts;
  };
}

int run(const Options& options) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const Camera base;
  std::vector<Camera> cameras;
  for (const auto& size : options.sizes) cameras.push_back(bench::camera_of_size(base, size));
  if (options.poses < 1) throw InputError("--poses", 0, "poses", std::to_string(options.poses), "at least 1");
  if (options.repeats < 1) throw InputError("--repeats", 0, "repeats", std::to_string(options.repeats), "at least 1");
  const double rss0 = bench::peak_rss_mib();
  const World world = bench::load_bench_world(options.world, options.bounds, "--world");
  const double rss_world = bench::peak_rss_mib();
  PoseSampling sampling;  // as `vantage bench` samples
  sampling.min_height = 0.3;
  sampling.max_height = 1.8;
  sampling.max_tilt = 0.4;
  const std::vector<Pose> pool = sample_free_poses(world, options.poses, options.seed, sampling);

  // The OctoMap tree is the world written and read back by liboctomap, as a planner would load its map.
  auto start = Clock::now();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("vantage_peers_" + std::to_string(::getpid()) + ".bt")).string();
  save_octomap(world, path);
  const octomap::OcTree tree(path);
  std::filesystem::remove(path);
  std::filesystem::remove(landmark_file_of(path));  // written beside a map with landmarks
  const double octomap_build_s = seconds_since(start);
  const double rss_octomap = bench::peak_rss_mib();
  const std::string open3d_problem = peers::Open3dPeer::self_test();
  if (!open3d_problem.empty()) std::printf("Open3D left out, its answers are wrong: %s\n", open3d_problem.c_str());
  start = Clock::now();
  const peers::Open3dPeer open3d(world);
  const double open3d_build_s = seconds_since(start);
  const double rss_open3d = bench::peak_rss_mib();
  start = Clock::now();
  auto evaluator = make_evaluator(options.backend, world);
  evaluator->evaluate(cameras.front(), std::span<const Pose>(pool).first(1), {.volumetric = false});
  const double vantage_build_s = seconds_since(start);

  const std::string label = bench::world_label(options.world);
  std::printf("machine: %s, %u hardware threads\n", cpu_model().c_str(), cores);
  std::printf("world: %s (%.1f M voxels); OctoMap tree %zu leaves, built in %.2f s (+%.0f MiB); Open3D scene %zu "
              "triangles, %.2f s (+%.0f MiB); %s built in %.2f s\n",
              label.c_str(), double(world.voxel_count()) * 1e-6, tree.getNumLeafNodes(), octomap_build_s,
              rss_octomap - rss_world, open3d.triangle_count(), open3d_build_s, rss_open3d - rss_octomap,
              options.backend.c_str(), vantage_build_s);
  std::printf("every tool: 1 warm-up pass, then the median of %d timed passes; Vantage one pose per call and batched\n",
              options.repeats);
  std::printf("%-3s %-9s %5s %11s %11s %11s %11s %9s %9s %13s %13s\n", "thr", "size", "poses", "vantage v/s",
              "per call", "castRay v/s", "open3d v/s", "x castRay", "x open3d", "castRay agree", "open3d agree");

  nlohmann::json cells = nlohmann::json::array();
  std::ostringstream csv;
  csv << "world,threads,width,height,poses,repeats,vantage_views_per_s,vantage_per_call_views_per_s,"
         "castray_views_per_s,open3d_views_per_s,"
         "speedup_vs_castray,speedup_vs_open3d,castray_identical_views,castray_pixel_agreement,"
         "open3d_identical_views,open3d_pixel_agreement\n";
  for (int threads : options.threads) {
    const int thread_count = threads > 0 ? threads : int(cores);
    auto vantage_t = make_evaluator(options.backend, world, {.threads = threads});
    vantage_t->evaluate(cameras.front(), std::span<const Pose>(pool).first(1), {.volumetric = false});
    for (const Camera& camera : cameras) {
      // castRay is the slowest: its warm one-pose cost sizes the pose count so that its warm-up and timed passes
      // fit the budget, with at least 16 poses (fewer would leave a batch too small to spread over the threads).
      const auto castray_pass =
          one_at_a_time([&](const Pose& p) { return peers::castray_counts(tree, world, camera, p, threads); });
      castray_pass(std::span<const Pose>(pool).first(1));
      const auto probe_start = Clock::now();
      castray_pass(std::span<const Pose>(pool).first(1));
      const double probe_rate = 1.0 / seconds_since(probe_start);
      const double fitting = options.budget_s * probe_rate / double(options.repeats + 1);
      const std::size_t n = std::size_t(std::clamp(fitting, std::min(16.0, double(pool.size())), double(pool.size())));
      const std::span<const Pose> poses = std::span<const Pose>(pool).first(n);

      std::vector<ViewCounts> castray, o3d, mine, mine_per_call;
      const double castray_rate = measure_rate(castray_pass, poses, options.repeats, castray);
      // A peer that fails its self test is still timed (its cost is real) but its ratio and agreement are not
      // presented as a comparison: they are reported as null.
      const double open3d_rate = measure_rate(
          one_at_a_time([&](const Pose& p) { return open3d.counts(camera, p, threads); }), poses, options.repeats, o3d);
      const bool open3d_valid = open3d_problem.empty();
      const double vantage_per_call_rate = measure_rate(
          one_at_a_time([&](const Pose& p) {
            return vantage_t->evaluate(camera, std::span<const Pose>(&p, 1), {.volumetric = false}).front();
          }),
          poses, options.repeats, mine_per_call);
      const double vantage_rate = measure_rate(
          [&](std::span<const Pose> batch) { return vantage_t->evaluate(camera, batch, {.volumetric = false}); }, poses,
          options.repeats, mine);
      Agreement with_castray, with_open3d;
      for (std::size_t k = 0; k < poses.size(); ++k) {
        with_castray.add(castray[k], mine[k], std::uint64_t(camera.pixel_count()));
        with_open3d.add(o3d[k], mine[k], std::uint64_t(camera.pixel_count()));
      }
      char size[32];
      std::snprintf(size, sizeof size, "%dx%d", camera.width, camera.height);
      std::printf("%-3d %-9s %5zu %11.1f %11.1f %11.2f %11.1f %8.1fx %8.1fx %6.1f%% %6.4f %6.1f%% %6.4f\n", thread_count,
                  size, poses.size(), vantage_rate, vantage_per_call_rate, castray_rate, open3d_rate, vantage_rate / castray_rate,
                  vantage_rate / open3d_rate, 100.0 * with_castray.view_agreement(), with_castray.pixel_agreement(),
                  100.0 * with_open3d.view_agreement(), with_open3d.pixel_agreement());
      std::fflush(stdout);
      cells.push_back({{"threads", thread_count}, {"width", camera.width}, {"height", camera.height},
                       {"poses", poses.size()}, {"repeats", options.repeats}, {"vantage_backend", options.backend},
                       {"vantage_views_per_s", vantage_rate}, {"vantage_per_call_views_per_s", vantage_per_call_rate},
                       {"speedup_per_call_vs_castray", vantage_per_call_rate / castray_rate},
                       {"castray_views_per_s", castray_rate},
                       {"open3d_views_per_s", open3d_rate}, {"speedup_vs_castray", vantage_rate / castray_rate},
                       {"open3d_valid", open3d_valid},
                       {"speedup_vs_open3d", open3d_valid ? nlohmann::json(vantage_rate / open3d_rate) : nlohmann::json()},
                       {"castray_identical_views", with_castray.view_agreement()},
                       {"castray_pixel_agreement", with_castray.pixel_agreement()},
                       {"open3d_identical_views", with_open3d.view_agreement()},
                       {"open3d_pixel_agreement", with_open3d.pixel_agreement()}});
      csv << label << ',' << thread_count << ',' << camera.width << ',' << camera.height << ',' << poses.size() << ','
          << options.repeats << ',' << vantage_rate << ',' << vantage_per_call_rate << ',' << castray_rate << ',' << open3d_rate << ',' << vantage_rate / castray_rate << ','
          << vantage_rate / open3d_rate << ',' << with_castray.view_agreement() << ','
          << with_castray.pixel_agreement() << ',' << with_open3d.view_agreement() << ','
          << with_open3d.pixel_agreement() << '\n';
    }
  }
  if (!options.out.empty()) {
    const nlohmann::json document = {
        {"machine", {{"cpu", cpu_model()}, {"hardware_threads", cores}}},
        {"world", {{"name", label}, {"path", options.world}, {"voxels", world.voxel_count()},
                   {"resolution", world.resolution()}, {"peak_rss_growth_mib", rss_world - rss0}}},
        {"vantage", {{"backend", options.backend}, {"description", evaluator->description()},
                     {"build_s", vantage_build_s}}},
        {"octomap", {{"leaves", tree.getNumLeafNodes()}, {"build_s", octomap_build_s},
                     {"peak_rss_growth_mib", rss_octomap - rss_world}}},
        {"open3d", {{"problem", open3d_problem}, {"triangles", open3d.triangle_count()}, {"build_s", open3d_build_s},
                    {"peak_rss_growth_mib", rss_open3d - rss_octomap}}},
        {"seed", options.seed}, {"repeats", options.repeats}, {"warmup_passes", 1}, {"cells", cells}};
    write_file_atomically(options.out, document.dump(2) + "\n");
  }
  if (!options.csv.empty()) write_file_atomically(options.csv, csv.str());
  return 0;
}

}  // namespace
}  // namespace vantage

int main(int argc, char** argv) {
  vantage::Options options;
  CLI::App app("Vantage beside OctoMap castRay and Open3D RaycastingScene: same world, poses and camera");
  app.add_option("--world", options.world, "OctoMap, scene (.yaml) or generated[:SEED]; default the built-in search room");
  app.add_option("--bounds", options.bounds, "Region of an OctoMap to load");
  app.add_option("--backend", options.backend, "The Vantage backend to compare")->capture_default_str();
  app.add_option("--sizes", options.sizes, "Image sizes, WIDTHxHEIGHT")->delimiter(',')->capture_default_str();
  app.add_option("--threads", options.threads, "Thread counts (0 = all cores)")->delimiter(',')->capture_default_str();
  app.add_option("--poses", options.poses, "Most poses per cell")->capture_default_str();
  app.add_option("--budget-s", options.budget_s,
                 "Seconds of castRay per cell (its warm-up and timed passes), which sets the pose count")
      ->capture_default_str();
  app.add_option("--repeats", options.repeats, "Timed passes per tool and cell (after one warm-up pass); the median is reported")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "Seed of the pose sampler")->capture_default_str();
  app.add_option("--out", options.out, "JSON results");
  app.add_option("--csv", options.csv, "CSV results");
  try {
    app.parse(argc, argv);
    if (options.world.empty()) options.world = vantage::asset_path("scenes/search_room.yaml").string();
    return vantage::run(options);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const vantage::InputError& error) {
    std::cerr << "vantage_bench_peers: error: " << error.what() << "\n";
    return 2;
  }
}
