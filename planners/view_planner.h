// The one interface every view planner implements (as OMPL's planners share base/Planner.h).
//
// A planner keeps its own state (a target probability, a visibility map, landmarks ...) beside the robot's
// belief map, which it is handed with every call. Each step of an episode (planners/episode.h):
//   start(...)    once, before the first view: the planner may ask for a first motion (e.g. to its start pose);
//   observe(...)  what the robot just saw, after the map has integrated it;
//   progress()    whether the task is complete (done) or cannot go on (no_progress), before planning again;
//   plan(...)     the next view, rated with an Evaluator the planner does not choose, within a termination
//                 condition; a choice is a motion for the robot;
//   moved(...)    what the motion really did (a safety stop the planner should remember); a motion cut short is
//                 followed by another plan() from where the robot stopped, before the next view.
// Planners never read a simulation's ground truth: only the episode's scorer does.
#pragma once

#include "engine/evaluator.h"
#include "robots/map_update.h"
#include "robots/robot.h"

#include <nlohmann/json_fwd.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace vantage::planners {

enum class PlanStatus {
  chose,              // a view was chosen: PlanResult::motion
  done,               // the task is complete (target found, object modelled)
  no_progress,        // the last view taught too little to go on (the modelling's "does not change")
  no_reachable_view,  // no candidate view can be reached (or is feasible)
  timeout,            // the termination condition ended planning before a choice
};
std::string to_string(PlanStatus status);

// When a planner must stop planning (OMPL's termination condition): a wall-time budget, an evaluation budget
// (poses sent to the engine), or a request from outside (Ctrl-C). The clock starts at construction.
class Termination {
 public:
  Termination() = default;
  Termination(double max_seconds, std::int64_t max_evaluations, const std::atomic<bool>* cancel = nullptr)
      : max_seconds_(max_seconds), max_evaluations_(max_evaluations), cancel_(cancel) {}
  // A fresh clock with the same budgets (each plan gets the whole budget).
  Termination restarted() const { return Termination(max_seconds_, max_evaluations_, cancel_); }
  bool reached(std::int64_t evaluations_so_far) const {
    if (cancel_ && cancel_->load()) return true;
    if (evaluations_so_far >= max_evaluations_) return true;
    return max_seconds_ < std::numeric_limits<double>::infinity() &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count() >= max_seconds_;
  }
  double max_seconds() const { return max_seconds_; }
  std::int64_t max_evaluations() const { return max_evaluations_; }

 private:
  double max_seconds_ = std::numeric_limits<double>::infinity();
  std::int64_t max_evaluations_ = std::numeric_limits<std::int64_t>::max();
  const std::atomic<bool>* cancel_ = nullptr;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

struct PlanResult {
  PlanStatus status = PlanStatus::no_reachable_view;
  robots::Motion motion;         // when status == chose
  std::int64_t evaluations = 0;  // poses sent to the engine by this plan
};

class ViewPlanner {
 public:
  virtual ~ViewPlanner() = default;
  virtual std::string name() const = 0;  // "visibility_map", "nbv_modelling", ...
  virtual std::optional<robots::Motion> start(robots::BeliefMap& /*map*/, const robots::RobotState& /*robot*/,
                                              Evaluator& /*evaluator*/) {
    return std::nullopt;
  }
  virtual void observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
                       const robots::MapUpdate& update) = 0;
  virtual PlanStatus progress() const = 0;  // chose (go on), done or no_progress
  virtual PlanResult plan(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator,
                          const Termination& termination) = 0;
  virtual void moved(const robots::MotionResult& /*result*/) {}
  // The planner's own account of its result, from its belief (e.g. where it thinks the target is), for the
  // run record; the episode's scorer holds it against the truth.
  virtual nlohmann::json outcome() const = 0;
};

}  // namespace vantage::planners
