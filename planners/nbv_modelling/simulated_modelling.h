// Object modelling in simulation, assembled as `vantage model` runs it: the ground truth rendered by a backend
// into a simulated stereo head on a simulated robot, the belief map that knows the room but not the grid box,
// the planner and the truth's judge, driven by one episode. Tests run exactly what the command runs.
#pragma once

#include "planners/episode.h"
#include "planners/nbv_modelling/modelling_truth.h"
#include "planners/nbv_modelling/object_modelling.h"
#include "robots/simulated_robot.h"

#include <memory>
#include <string>
#include <vector>

namespace vantage::planners::nbv_modelling {

class SimulatedModelling {
 public:
  // `truth` and `robot` must outlive this. Throws InputError (file "", field = the parameter) before anything
  // runs.
  SimulatedModelling(const World& truth, const robots::RobotDescription& robot, const ModellingParameters& parameters,
                     const EvaluatorFactory& make_backend, const RobotFactory& make_robot = {});
  // Runs the episode; after every view (before on_view) the belief is held against the truth (true_coverage()).
  // result.truth adds views_to_observable_coverage_95: the first view after which 95 % of the observable true
  // surface (modelling_truth.h) is observed (null if none).
  EpisodeResult run(const Episode::ViewCallback& on_view = {});
  // The truth's judgement of the belief after each view so far (in simulation only: the planner never sees it).
  const std::vector<TrueCoverage>& true_coverage() const { return true_coverage_; }

  ObjectModelling& planner() { return *modelling_; }
  robots::BeliefMap& map() { return *map_; }
  robots::Robot& robot() { return *robot_; }
  Evaluator& evaluator() { return *rater_; }

 private:
  const ModellingParameters parameters_;
  std::unique_ptr<robots::BeliefMap> map_;
  std::unique_ptr<ObjectModelling> modelling_;
  std::unique_ptr<ModellingScorer> scorer_;
  std::unique_ptr<Evaluator> truth_renderer_, rater_;
  std::unique_ptr<robots::FrameSource> stereo_;  // the simulated head, unless make_robot gave the robot
  std::unique_ptr<robots::Robot> robot_;
  std::vector<TrueCoverage> true_coverage_;
};

}  // namespace vantage::planners::nbv_modelling
