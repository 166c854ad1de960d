// Google Benchmark micro-benchmarks of the pieces behind a score: building a world from a scene file, re-meshing
// after a brick changes, one view, and a batch of views, per backend. End-to-end figures (views/s over image
// sizes, batches, worlds and threads) come from `vantage bench`; these isolate the steps.
#include "engine/evaluator.h"
#include "engine/face_mesh.h"
#include "engine/pose_sampling.h"
#include "engine/scene.h"
#include "engine/synthetic_world.h"

#include <benchmark/benchmark.h>

#include <deque>
#include <memory>

namespace vantage {
namespace {

const World& search_room() {
  static const World world = load_scene(VANTAGE_SOURCE_DIR "/assets/scenes/search_room.yaml");
  return world;
}

std::vector<Pose> poses_in(const World& world, int count) {
  PoseSampling sampling;
  sampling.min_height = 0.3;
  sampling.max_height = 1.8;
  sampling.max_tilt = 0.4;
  return sample_free_poses(world, count, 1, sampling);
}

void BM_SceneBuild_SearchRoom(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(load_scene(VANTAGE_SOURCE_DIR "/assets/scenes/search_room.yaml"));
}
BENCHMARK(BM_SceneBuild_SearchRoom)->Unit(benchmark::kMillisecond);

void BM_SyntheticMapBuild(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(make_synthetic_map({}));
  state.counters["voxels"] = double(make_synthetic_map({}).voxel_count());
}
BENCHMARK(BM_SyntheticMapBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_FaceMeshFull(benchmark::State& state) {
  const World& world = search_room();
  for (auto _ : state) benchmark::DoNotOptimize(mesh_world(world, FaceSet::visible));
}
BENCHMARK(BM_FaceMeshFull)->Unit(benchmark::kMillisecond);

// A planner's loop: one voxel changes (a brick goes from uniform to dense and back), then the next view is scored.
// The backend must pick the change up incrementally; this times that update plus one 160×120 view.
void BM_BrickUpdateThenView(benchmark::State& state, const char* backend) {
  World world = load_scene(VANTAGE_SOURCE_DIR "/assets/scenes/search_room.yaml");  // mutated: not the shared one
  auto evaluator = make_evaluator(backend, world, {.threads = 1});
  const std::vector<Pose> poses = poses_in(world, 1);
  const Camera camera;
  const EvaluateOptions options{.volumetric = false};
  evaluator->evaluate(camera, poses, options);
  const Eigen::Vector3i voxel = world.dims() / 2;
  const Cell original = world.at(voxel);
  bool flip = false;
  for (auto _ : state) {
    world.set(voxel, flip ? original : Cell::unknown());
    flip = !flip;
    benchmark::DoNotOptimize(evaluator->evaluate(camera, poses, options));
  }
}

void BM_OneView(benchmark::State& state, const char* backend) {
  const World& world = search_room();
  auto evaluator = make_evaluator(backend, world, {.threads = 1});
  const std::vector<Pose> poses = poses_in(world, 16);
  const Camera camera;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluator->evaluate(camera, std::span<const Pose>(poses).subspan(k, 1), {.volumetric = false}));
    k = (k + 1) % poses.size();
  }
  state.counters["views/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Batch256(benchmark::State& state, const char* backend) {
  const World& world = search_room();
  auto evaluator = make_evaluator(backend, world, {.threads = int(state.range(0))});
  const std::vector<Pose> poses = poses_in(world, 256);
  const Camera camera;
  for (auto _ : state) benchmark::DoNotOptimize(evaluator->evaluate(camera, poses, {.volumetric = false}));
  state.counters["views/s"] = benchmark::Counter(256.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}

// Registered per backend name at start-up, so a backend added to backend_names() is measured without edits here.
const bool registered = [] {
  for (const std::string& name : backend_names()) {
    static std::deque<std::string> names;  // stable addresses: the benchmarks keep the pointers
    names.push_back(name);
    const char* backend = names.back().c_str();
    // Wall time (UseRealTime), for the times and the views/s rates: the backends work on other threads (Embree's
    // pool, the GL driver's), so the main thread's CPU time would inflate the rates.
    benchmark::RegisterBenchmark(("BM_BrickUpdateThenView/" + name).c_str(), BM_BrickUpdateThenView, backend)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_OneView/" + name).c_str(), BM_OneView, backend)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    if (name != "reference")  // the oracle at 256 views would dominate the run; its one-view figure suffices
      benchmark::RegisterBenchmark(("BM_Batch256/" + name).c_str(), BM_Batch256, backend)
          ->Arg(1)
          ->Arg(0)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  }
  return true;
}();

}  // namespace
}  // namespace vantage

BENCHMARK_MAIN();
