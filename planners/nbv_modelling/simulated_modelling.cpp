#include "planners/nbv_modelling/simulated_modelling.h"

namespace vantage::planners::nbv_modelling {

SimulatedModelling::SimulatedModelling(const World& truth, const robots::RobotDescription& robot,
                                       const ModellingParameters& parameters, const EvaluatorFactory& make_backend,
                                       const RobotFactory& make_robot)
    : parameters_(parameters) {
  map_ = std::make_unique<robots::BeliefMap>(initial_belief(truth, parameters_), parameters_.sensor_model,
                                             robot.stereo.max_depth);
  truth_renderer_ = make_backend(truth);
  rater_ = make_backend(map_->world());
  modelling_ = std::make_unique<ObjectModelling>(*map_, robot, parameters_);
  scorer_ = std::make_unique<ModellingScorer>(truth, parameters_, observable_surface(*truth_renderer_, truth, robot, parameters_));
  if (make_robot) {
    robot_ = make_robot(robots::HeadConfiguration{});
  } else {
    stereo_ = robots::make_simulated_head(*truth_renderer_, truth, robot, parameters_.seed, parameters_.stereo_stride);
    // The robot reaches 6-DOF camera poses (no walks), so its footprint map is never made.
    robot_ = std::make_unique<robots::SimulatedRobot>(truth, robot, *stereo_, robots::HeadConfiguration{}, 0.1);
  }
}

EpisodeResult SimulatedModelling::run(const Episode::ViewCallback& on_view) {
  EpisodeSettings settings;
  settings.max_views = parameters_.max_views;
  Episode episode(*modelling_, *robot_, *map_, *rater_, settings, scorer_.get());
  true_coverage_.clear();
  EpisodeResult result = episode.run([&](const EpisodeStep& step, const robots::StereoFrame& frame) {
    true_coverage_.push_back(scorer_->coverage(map_->world()));
    if (on_view) on_view(step, frame);
  });
  result.truth["views_to_observable_coverage_95"] = nullptr;
  for (std::size_t v = 0; v < true_coverage_.size(); ++v)
    if (true_coverage_[v].observable_fraction() >= 0.95) {
      result.truth["views_to_observable_coverage_95"] = v + 1;
      break;
    }
  return result;
}

}  // namespace vantage::planners::nbv_modelling
