#include "planners/active_classification/classification_run.h"

#include "engine/evaluator.h"
#include "engine/splitmix.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>

namespace vantage::planners::active_classification {
namespace {

// One scene's world, its evaluator and the renders taken so far (a view renders the same every time; only the
// noise differs).
class SceneViews {
 public:
  SceneViews(const ClassifierModel& model, const TabletopScene& scene, const std::string& backend)
      : model_(model), world_(tabletop_world(scene)) {
    BackendOptions options;
    options.threads = 1;
    evaluator_ = make_evaluator(backend, world_, options);
  }
  const LabelImage& image(int viewpoint) {
    auto found = renders_.find(viewpoint);
    if (found == renders_.end())
      found = renders_
                  .emplace(viewpoint, evaluator_->render(model_.camera, view_pose(model_.planning.viewpoints[viewpoint],
                                                                                   model_.planning.radius)))
                  .first;
    return found->second;
  }

 private:
  const ClassifierModel& model_;
  World world_;
  std::unique_ptr<Evaluator> evaluator_;
  std::map<int, LabelImage> renders_;
};

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  // splitmix64 of the pair: seeds for independent streams.
  return splitmix64_finalise(a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull);
}

}  // namespace

std::vector<EpisodeRow> run_classification(const ClassifierModel& model, const Policy* policy,
                                           const RunOptions& options,
                                           const std::function<void(const RunProgress&)>& progress) {
  const int M = model.planning.hypothesis_count(), X = model.planning.viewpoint_count();
  const int per_scene = options.starts * static_cast<int>(options.strategies.size());
  std::vector<EpisodeRow> rows(static_cast<std::size_t>(options.scenes * per_scene));
  std::atomic<int> scenes_done{0};
  std::atomic<std::size_t> episodes{0};
  std::mutex report;
  with_backend_threads(options.backend, [&] {
    tbb::parallel_for(0, options.scenes, [&](int scene) {
      const int truth = scene % M;
      const std::uint64_t scene_seed = options.scene_seed_base + static_cast<std::uint64_t>(scene);
      SceneViews views(model, generate_tabletop_scene(truth, scene_seed, model.options.objects), options.backend);
      std::mt19937_64 start_rng(mix(options.seed, scene_seed));
      for (int start = 0; start < options.starts; ++start) {
        const int start_viewpoint = std::uniform_int_distribution<int>(0, X - 1)(start_rng);
        for (std::size_t s = 0; s < options.strategies.size(); ++s) {
          std::map<int, int> visits;
          const auto measure = [&](int viewpoint) {
            std::mt19937_64 noise(mix(mix(options.seed, scene_seed), mix(start, mix(viewpoint, visits[viewpoint]++))));
            return model.detect(views.image(viewpoint), noise);
          };
          std::mt19937_64 choice_rng(mix(mix(options.seed + 1, scene_seed), mix(start, s)));
          EpisodeRow& row = rows[static_cast<std::size_t>(scene * per_scene + start * options.strategies.size() + s)];
          row.scene = scene;
          row.scene_seed = scene_seed;
          row.truth = truth;
          row.start = start;
          row.start_viewpoint = start_viewpoint;
          row.strategy = options.strategies[s];
          // Time spent deciding, apart from rendering and detecting (the measure calls).
          double measuring = 0;
          const auto timed_measure = [&](int viewpoint) {
            const auto t0 = std::chrono::steady_clock::now();
            const Measurement m = measure(viewpoint);
            measuring += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            return m;
          };
          const auto t0 = std::chrono::steady_clock::now();
          row.record = run_episode(row.strategy, model.planning, policy, start_viewpoint, truth, timed_measure,
                                   options.strategy, choice_rng);
          row.online_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - measuring;
          ++episodes;
        }
      }
      const int done = ++scenes_done;
      if (progress) {
        const std::lock_guard lock(report);
        progress({done, options.scenes, episodes.load()});
      }
    });
  });
  return rows;
}

std::vector<Confusion> single_view_confusions(const ClassifierModel& model, std::uint64_t scene_seed_base, int scenes,
                                              int views, const std::vector<double>& noise_scales, std::uint64_t seed,
                                              const std::string& backend) {
  const int M = model.planning.hypothesis_count(), X = model.planning.viewpoint_count();
  const std::size_t L = noise_scales.size();
  const Confusion empty(M, std::vector<int>(M, 0));
  std::vector<std::vector<Confusion>> per_scene(static_cast<std::size_t>(scenes), std::vector<Confusion>(L, empty));
  with_backend_threads(backend, [&] {
    tbb::parallel_for(0, scenes, [&](int scene) {
      const int truth = scene % M;
      const std::uint64_t scene_seed = scene_seed_base + static_cast<std::uint64_t>(scene);
      SceneViews images(model, generate_tabletop_scene(truth, scene_seed, model.options.objects), backend);
      std::mt19937_64 rng(mix(seed, scene_seed));
      for (int v = 0; v < views; ++v) {
        const int viewpoint = std::uniform_int_distribution<int>(0, X - 1)(rng);
        for (std::size_t level = 0; level < L; ++level) {
          const DepthNoise noise{noise_scales[level]};
          const Measurement measured = model.detect(images.image(viewpoint), rng, &noise);
          Belief belief = uniform_belief(M);
          if (measured.observation >= 0)
            belief = bayes_update(model.planning, belief, viewpoint, measured.observation, measured.occlusion);
          ++per_scene[scene][level][truth][best_decision(model.planning, belief).hypothesis];
        }
      }
    });
  });
  std::vector<Confusion> confusions(L, empty);
  for (const auto& levels : per_scene)
    for (std::size_t level = 0; level < L; ++level)
      for (int t = 0; t < M; ++t)
        for (int d = 0; d < M; ++d) confusions[level][t][d] += levels[level][t][d];
  return confusions;
}

}  // namespace vantage::planners::active_classification
