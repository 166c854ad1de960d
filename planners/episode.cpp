#include "planners/episode.h"

#include <chrono>

namespace vantage::planners {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

EpisodeEnd end_of(PlanStatus status) {
  switch (status) {
    case PlanStatus::done: return EpisodeEnd::done;
    case PlanStatus::no_progress: return EpisodeEnd::no_progress;
    case PlanStatus::timeout: return EpisodeEnd::timeout;
    case PlanStatus::chose:
    case PlanStatus::no_reachable_view: break;
  }
  return EpisodeEnd::no_reachable_view;
}

}  // namespace

std::string to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::chose: return "chose";
    case PlanStatus::done: return "done";
    case PlanStatus::no_progress: return "no_progress";
    case PlanStatus::no_reachable_view: return "no_reachable_view";
    case PlanStatus::timeout: return "timeout";
  }
  return "?";
}

std::string to_string(EpisodeEnd end) {
  switch (end) {
    case EpisodeEnd::done: return "done";
    case EpisodeEnd::no_progress: return "no_progress";
    case EpisodeEnd::no_reachable_view: return "no_reachable_view";
    case EpisodeEnd::timeout: return "timeout";
    case EpisodeEnd::max_views: return "max_views";
  }
  return "?";
}

Episode::Episode(ViewPlanner& planner, robots::Robot& robot, robots::BeliefMap& map, Evaluator& evaluator,
                 EpisodeSettings settings, const OutcomeScorer* scorer)
    : planner_(planner), robot_(robot), map_(map), evaluator_(evaluator), settings_(settings), scorer_(scorer) {}

EpisodeStep Episode::observe(int view) {
  const auto start = std::chrono::steady_clock::now();
  frame_ = robot_.capture();
  const robots::MapUpdate update = map_.integrate(frame_);
  EpisodeStep step;
  step.view = view;
  step.robot = robot_.state();
  planner_.observe(map_, step.robot, frame_, update);
  step.observe_s = seconds_since(start);
  return step;
}

EpisodeResult Episode::run(const ViewCallback& on_view) {
  EpisodeResult result;
  const auto position = [&] {
    const robots::RobotState s = robot_.state();
    return Eigen::Vector2d(s.head.x, s.head.y);
  };
  if (const auto first = planner_.start(map_, robot_.state(), evaluator_)) planner_.moved(robot_.execute(*first));
  result.trajectory.push_back(position());
  result.steps.push_back(observe(1));
  if (on_view) on_view(result.steps.back(), frame_);
  for (;;) {
    if (const PlanStatus progress = planner_.progress(); progress != PlanStatus::chose) {
      result.end = end_of(progress);
      break;
    }
    if (int(result.steps.size()) >= settings_.max_views) {
      result.end = EpisodeEnd::max_views;
      break;
    }
    // A motion cut short (a safety stop) is planned again from where the robot stopped, at most
    // max_replans_per_view times, before the view is taken anyway: the chosen view was rated from elsewhere.
    int plans = 0;
    std::int64_t evaluations = 0;
    double planning_s = 0, motion_s = 0;
    bool stopped = false;
    for (int attempt = 0; attempt <= settings_.max_replans_per_view; ++attempt) {
      auto start = std::chrono::steady_clock::now();
      const PlanResult plan = planner_.plan(map_, robot_.state(), evaluator_, settings_.per_plan.restarted());
      planning_s += seconds_since(start);
      ++plans;
      evaluations += plan.evaluations;
      if (plan.status != PlanStatus::chose) {
        result.end = end_of(plan.status);
        stopped = true;
        break;
      }
      start = std::chrono::steady_clock::now();
      const robots::MotionResult motion = robot_.execute(plan.motion);
      motion_s += seconds_since(start);
      planner_.moved(motion);
      result.trajectory.push_back(position());
      if (motion.completed) break;
    }
    if (stopped) break;
    EpisodeStep step = observe(int(result.steps.size()) + 1);
    step.plans = plans;
    step.evaluations = evaluations;
    step.planning_s = planning_s;
    step.motion_s = motion_s;
    result.steps.push_back(step);
    if (on_view) on_view(result.steps.back(), frame_);
  }
  if (scorer_) result.truth = scorer_->score(planner_.outcome(), map_);
  return result;
}

}  // namespace vantage::planners
