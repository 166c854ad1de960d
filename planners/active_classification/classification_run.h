// Episodes of active classification on rendered tabletop scenes (paper 004, section VIII-A): per scene, the true
// hypothesis, several start viewpoints, and every strategy from each start. A measurement renders the scene from
// the viewpoint (the engine), adds the depth noise and runs the detector (observation_model.h); the Bayes update
// uses the observation model of the cloud's occlusion state. Outcomes are scored against the scene's truth.
//
// The noise of a view depends on the scene, the start, the viewpoint and how often it was measured, not on the
// strategy: strategies that take the same view see the same cloud (common random numbers for paired comparisons).
#pragma once

#include "planners/active_classification/observation_model.h"
#include "planners/active_classification/pomdp_solver.h"
#include "planners/active_classification/view_strategies.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

struct RunOptions {
  int scenes = 70;                      // scene i is for hypothesis i mod 7
  int starts = 6;                       // start viewpoints per scene, drawn from the seed
  std::uint64_t scene_seed_base = 1000000;  // scene i is generated from seed base + i (training uses no scene)
  std::uint64_t seed = 1;               // starts and noise
  std::vector<Strategy> strategies = {Strategy::nvp, Strategy::greedy_mi, Strategy::random, Strategy::static_view};
  StrategyOptions strategy;
  std::string backend = "embree";
};

struct EpisodeRow {
  int scene = 0;
  std::uint64_t scene_seed = 0;
  int truth = 0;
  int start = 0;        // index among the scene's starts
  int start_viewpoint = 0;
  Strategy strategy = Strategy::nvp;
  EpisodeRecord record;
  double online_seconds = 0;  // spent choosing actions (not rendering or detecting)
};

struct RunProgress {
  int scenes_done = 0, scenes = 0;
  std::size_t episodes = 0;
};

// Every episode, ordered by scene, start and strategy. `policy` is needed when the strategies include nvp.
std::vector<EpisodeRow> run_classification(const ClassifierModel& model, const Policy* policy,
                                           const RunOptions& options,
                                           const std::function<void(const RunProgress&)>& progress = {});

// Single-view decisions (the static strategy) on scenes of the given seeds, at each depth-noise scale: per scene
// (hypothesis i mod 7), `views` random planning viewpoints, one measurement each, the most probable hypothesis.
// Returns per noise scale the 7 × 7 confusion counts [truth][decision].
using Confusion = std::vector<std::vector<int>>;
std::vector<Confusion> single_view_confusions(const ClassifierModel& model, std::uint64_t scene_seed_base, int scenes,
                                              int views, const std::vector<double>& noise_scales, std::uint64_t seed,
                                              const std::string& backend);

}  // namespace vantage::planners::active_classification
