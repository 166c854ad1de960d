// The episode loop (planners/episode.h) with a scripted planner and robot: the order of the calls, replanning
// after a motion cut short, the end statuses, the trajectory, and the scorer called once at the end.
#include "planners/episode.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace vantage::planners {
namespace {

// A robot on a line: each motion walks to head.x, unless x is in `walls`, where it stops 1 m short.
class LineRobot : public robots::Robot {
 public:
  std::vector<double> walls;
  std::vector<std::string>* log = nullptr;
  const robots::RobotDescription& description() const override { return description_; }
  robots::RobotState state() const override { return {head_, Pose(Eigen::Translation3d(head_.x, 0, 1)), walked_}; }
  robots::MotionResult execute(const robots::Motion& motion) override {
    robots::MotionResult result;
    double goal = motion.head.x;
    if (std::find(walls.begin(), walls.end(), goal) != walls.end()) {
      result.completed = false;
      result.blocked = Eigen::Vector2d(goal, 0);
      goal -= 1;
    }
    result.walked = std::abs(goal - head_.x);
    walked_ += result.walked;
    head_.x = goal;
    log->push_back("execute " + std::to_string(int(goal)));
    return result;
  }
  robots::StereoFrame capture() override {
    log->push_back("capture " + std::to_string(int(head_.x)));
    robots::StereoFrame frame;
    frame.left_pose = state().left_camera;
    return frame;
  }

 private:
  robots::RobotDescription description_;
  robots::HeadConfiguration head_;
  double walked_ = 0;
};

// Plans x = 2, 4, 6, ... and is done after `done_after` views.
class StepPlanner : public ViewPlanner {
 public:
  int done_after = 100;
  PlanStatus plan_status = PlanStatus::chose;
  std::vector<std::string>* log = nullptr;
  int views = 0, blocked = 0;
  std::string name() const override { return "step"; }
  void observe(robots::BeliefMap&, const robots::RobotState& robot, const robots::StereoFrame&, const robots::MapUpdate&) override {
    ++views;
    log->push_back("observe " + std::to_string(int(robot.head.x)));
  }
  PlanStatus progress() const override { return views >= done_after ? PlanStatus::done : PlanStatus::chose; }
  PlanResult plan(robots::BeliefMap&, const robots::RobotState& robot, Evaluator&, const Termination&) override {
    log->push_back("plan from " + std::to_string(int(robot.head.x)));
    PlanResult result;
    result.status = plan_status;
    result.motion.head.x = robot.head.x + 2;
    result.evaluations = 3;
    return result;
  }
  void moved(const robots::MotionResult& result) override { blocked += !result.completed; }
  nlohmann::json outcome() const override { return {{"views", views}}; }
};

class CountingScorer : public OutcomeScorer {
 public:
  mutable int calls = 0;
  nlohmann::json score(const nlohmann::json& outcome, const robots::BeliefMap&) const override {
    ++calls;
    return {{"views_seen", outcome.at("views")}};
  }
};

// The episode never reads the evaluator itself; the planner above does not either.
class NoEvaluator : public Evaluator {
 public:
  std::string name() const override { return "none"; }
  std::string description() const override { return "none"; }
  std::vector<ViewCounts> evaluate(const Camera&, std::span<const Pose>, const EvaluateOptions&) override { return {}; }
  LabelImage render(const Camera&, const Pose&) override { return {}; }
  std::vector<PointVisibility> point_visibility(const Camera&, std::span<const Pose>,
                                                std::span<const Eigen::Vector3d>) override {
    return {};
  }
};

struct Fixture {
  std::vector<std::string> log;
  LineRobot robot;
  StepPlanner planner;
  robots::BeliefMap map{World(Eigen::Vector3d::Zero(), 1.0, {20, 1, 1}), robots::SensorModel::hard, 5.0};
  NoEvaluator evaluator;
  CountingScorer scorer;
  Fixture() {
    robot.log = &log;
    planner.log = &log;
  }
};

TEST(Episode, ObservesPlansAndExecutesInTurnUntilThePlannerIsDone) {
  Fixture f;
  f.planner.done_after = 3;
  Episode episode(f.planner, f.robot, f.map, f.evaluator, EpisodeSettings{.max_views = 10}, &f.scorer);
  const EpisodeResult result = episode.run();
  const std::vector<std::string> expected{"capture 0", "observe 0", "plan from 0", "execute 2", "capture 2", "observe 2",
                                          "plan from 2", "execute 4", "capture 4", "observe 4"};
  EXPECT_EQ(f.log, expected);
  EXPECT_EQ(result.end, EpisodeEnd::done);
  ASSERT_EQ(result.steps.size(), 3u);
  EXPECT_EQ(result.steps[0].plans, 0);
  EXPECT_EQ(result.steps[2].plans, 1);
  EXPECT_EQ(result.steps[2].evaluations, 3);
  EXPECT_EQ(result.steps[2].robot.walked, 4);
  EXPECT_EQ(result.trajectory.size(), 3u);  // the start and two motions
  EXPECT_EQ(f.scorer.calls, 1);
  EXPECT_EQ(result.truth.at("views_seen").get<int>(), 3);
}

TEST(Episode, AMotionCutShortIsPlannedAgainFromWhereTheRobotStopped) {
  Fixture f;
  f.robot.walls = {2};  // the first walk stops at x = 1
  Episode episode(f.planner, f.robot, f.map, f.evaluator, EpisodeSettings{.max_views = 2, .max_replans_per_view = 1});
  const EpisodeResult result = episode.run();
  const std::vector<std::string> expected{"capture 0", "observe 0", "plan from 0", "execute 1", "plan from 1",
                                          "execute 3", "capture 3", "observe 3"};
  EXPECT_EQ(f.log, expected);
  EXPECT_EQ(result.end, EpisodeEnd::max_views);
  EXPECT_EQ(result.steps[1].plans, 2);
  EXPECT_EQ(f.planner.blocked, 1);
  EXPECT_EQ(result.trajectory.size(), 3u);  // start, the stop, the goal
  EXPECT_TRUE(result.truth.is_null());      // no scorer
}

TEST(Episode, WithoutReplansTheViewIsTakenWhereTheRobotStopped) {
  Fixture f;
  f.robot.walls = {2};
  Episode episode(f.planner, f.robot, f.map, f.evaluator, EpisodeSettings{.max_views = 2, .max_replans_per_view = 0});
  episode.run();
  EXPECT_EQ(f.log.back(), "observe 1");
}

TEST(Episode, APlanThatChoosesNothingEndsTheEpisodeWithItsStatus) {
  for (const auto& [status, end] : {std::pair{PlanStatus::no_reachable_view, EpisodeEnd::no_reachable_view},
                                    std::pair{PlanStatus::timeout, EpisodeEnd::timeout}}) {
    Fixture f;
    f.planner.plan_status = status;
    Episode episode(f.planner, f.robot, f.map, f.evaluator, EpisodeSettings{.max_views = 5});
    const EpisodeResult result = episode.run();
    EXPECT_EQ(result.end, end) << to_string(status);
    EXPECT_EQ(result.steps.size(), 1u);
  }
}

TEST(Termination, BudgetsOfEvaluationsAndRequestsFromOutside) {
  const Termination none;
  EXPECT_FALSE(none.reached(1'000'000'000));
  const Termination budget(1e9, 100);
  EXPECT_FALSE(budget.reached(99));
  EXPECT_TRUE(budget.reached(100));
  std::atomic<bool> stop{false};
  const Termination interruptible(1e9, 100, &stop);
  EXPECT_FALSE(interruptible.reached(0));
  stop = true;
  EXPECT_TRUE(interruptible.reached(0));
  EXPECT_TRUE(Termination(0.0, 100).reached(0));  // no time at all
}

}  // namespace
}  // namespace vantage::planners
