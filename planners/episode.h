// One observe → plan → execute loop for any planner on any robot (planners/view_planner.h, robots/robot.h):
//   capture a frame → integrate it into the belief map → planner.observe → [planner.progress: stop?] →
//   planner.plan → robot.execute → planner.moved (→ plan again after a motion cut short) → capture ...
// The episode is also the one place where a simulation's ground truth is read: an OutcomeScorer, given by the
// simulation, holds the planner's outcome against the truth at the end. The planner itself never sees it.
#pragma once

#include "planners/view_planner.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <vector>

namespace vantage::planners {

// Makes an evaluator on a world: how a caller hands a simulation the backend it chose (planners never name one).
// Makes the robot an episode drives, given where the planner's parameters start it: a real robot behind a driver
// (robots/driver_robot.h) instead of the simulated one. Empty: the simulated robot in the ground truth.
using RobotFactory = std::function<std::unique_ptr<robots::Robot>(const robots::HeadConfiguration& start)>;
using EvaluatorFactory = std::function<std::unique_ptr<Evaluator>(const World&)>;

enum class EpisodeEnd { done, no_progress, no_reachable_view, timeout, max_views };
std::string to_string(EpisodeEnd end);

struct EpisodeSettings {
  int max_views = 15;
  int max_replans_per_view = 0;  // plans after a motion cut short, before the view is taken anyway
  Termination per_plan{};        // each plan's budget (its clock restarts for every plan)
};

struct EpisodeStep {  // one view
  int view = 0;
  robots::RobotState robot;  // where the view was taken
  int plans = 0;             // plan() calls that led to it (0 for the first view)
  std::int64_t evaluations = 0;
  double planning_s = 0, motion_s = 0, observe_s = 0;  // wall time
};

// A simulation's judge: the only reader of the ground truth besides the simulated robot and its sensors.
class OutcomeScorer {
 public:
  virtual ~OutcomeScorer() = default;
  // `outcome` is the planner's own account (ViewPlanner::outcome()); the verdict goes into the run record.
  virtual nlohmann::json score(const nlohmann::json& outcome, const robots::BeliefMap& map) const = 0;
};

struct EpisodeResult {
  std::vector<EpisodeStep> steps;
  EpisodeEnd end = EpisodeEnd::max_views;
  std::vector<Eigen::Vector2d> trajectory;  // base (x, y): the start, then after every motion
  nlohmann::json truth;                     // the scorer's verdict (null without a scorer)
};

class Episode {
 public:
  // Every argument must outlive the episode; `evaluator` rates views on map.world().
  Episode(ViewPlanner& planner, robots::Robot& robot, robots::BeliefMap& map, Evaluator& evaluator,
          EpisodeSettings settings, const OutcomeScorer* scorer = nullptr);
  // Sees each view once the planner has observed it, with the frame the robot captured there.
  using ViewCallback = std::function<void(const EpisodeStep&, const robots::StereoFrame&)>;
  // The whole loop.
  EpisodeResult run(const ViewCallback& on_view = {});

 private:
  EpisodeStep observe(int view);

  ViewPlanner& planner_;
  robots::Robot& robot_;
  robots::BeliefMap& map_;
  Evaluator& evaluator_;
  EpisodeSettings settings_;
  const OutcomeScorer* scorer_;
  robots::StereoFrame frame_;  // the last one captured
};

}  // namespace vantage::planners
