// The object search in simulation, assembled as `vantage search` runs it: the ground truth rendered by a
// backend into a simulated stereo head on a simulated walking robot, a simulated detector, the belief map, the
// planner, and the truth's judge, driven by one episode. Tests run exactly what the command runs.
#pragma once

#include "planners/episode.h"
#include "planners/visibility_map/object_search.h"
#include "planners/visibility_map/search_truth.h"
#include "robots/simulated_robot.h"

#include <memory>
#include <string>

namespace vantage::planners::visibility_map {

class SimulatedSearch {
 public:
  // `truth` and `robot` must outlive this. Both the truth's renderer and the planner's evaluator come from
  // `make_backend`. Throws InputError (file "", field = the parameter, or target_id for a scene
  // without the target) before anything runs.
  SimulatedSearch(const World& truth, const robots::RobotDescription& robot, const SearchParameters& parameters,
                  const EvaluatorFactory& make_backend, const RobotFactory& make_robot = {});
  EpisodeResult run(const Episode::ViewCallback& on_view = {});

  ObjectSearch& planner() { return *search_; }
  robots::BeliefMap& map() { return *map_; }
  robots::Robot& robot() { return *robot_; }
  const SimulatedDetector& detector() const { return *detector_; }
  const SearchScorer& scorer() const { return *scorer_; }
  Evaluator& evaluator() { return *rater_; }

 private:
  const SearchParameters parameters_;
  std::unique_ptr<SearchScorer> scorer_;
  std::unique_ptr<robots::BeliefMap> map_;
  std::unique_ptr<Evaluator> truth_renderer_, rater_;
  std::unique_ptr<robots::FrameSource> stereo_;  // the simulated head, unless make_robot gave the robot
  std::unique_ptr<robots::Robot> robot_;
  std::unique_ptr<SimulatedDetector> detector_;
  std::unique_ptr<ObjectSearch> search_;
};

}  // namespace vantage::planners::visibility_map
