#include "planners/visibility_map/simulated_search.h"

namespace vantage::planners::visibility_map {

SimulatedSearch::SimulatedSearch(const World& truth, const robots::RobotDescription& robot,
                                 const SearchParameters& parameters, const EvaluatorFactory& make_backend,
                                 const RobotFactory& make_robot)
    : parameters_(parameters) {
  const SearchParameters& p = parameters_;
  scorer_ = std::make_unique<SearchScorer>(truth, p.target_id);
  map_ = std::make_unique<robots::BeliefMap>(initial_belief(truth, robot, p), robots::SensorModel::log_odds,
                                             robot.stereo.max_depth);
  const robots::HeadConfiguration start = start_configuration(robot, p);
  check_start_in_free_space(truth, robot, p);
  truth_renderer_ = make_backend(truth);
  rater_ = make_backend(map_->world());
  detector_ = std::make_unique<SimulatedDetector>(
      std::uint16_t(p.target_id), detector_model(p, robot.recognition_min_range, robot.recognition_max_range),
      p.seed * 7919 + 17);
  search_ = std::make_unique<ObjectSearch>(*map_, robot, p, *detector_);
  if (make_robot) {
    robot_ = make_robot(start);
  } else {
    stereo_ = robots::make_simulated_head(*truth_renderer_, truth, robot, p.seed, p.stereo_stride);
    robot_ = std::make_unique<robots::SimulatedRobot>(truth, robot, *stereo_, start, p.xy_step);
  }
}

EpisodeResult SimulatedSearch::run(const Episode::ViewCallback& on_view) {
  EpisodeSettings settings;
  settings.max_views = parameters_.max_views;
  settings.max_replans_per_view = parameters_.max_replans_per_view;
  Episode episode(*search_, *robot_, *map_, *rater_, settings, scorer_.get());
  return episode.run(on_view);
}

}  // namespace vantage::planners::visibility_map
