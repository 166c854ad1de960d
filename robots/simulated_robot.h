// The simulated robot: a head on a walking base in the ground-truth world. Walks follow the planned waypoints
// over the truth's footprint map (robots/navigation.h) and stop in the last cell before one the real room
// blocks, as a robot walking with a safety stop would; a 6-DOF camera pose is reached at once (the planner has
// checked its posture). Frames come from whatever FrameSource it is given (the simulated head, usually).
#pragma once

#include "robots/navigation.h"
#include "robots/robot.h"

#include <memory>
#include <optional>

namespace vantage::robots {

// The simulated head the robot file asks for (`stereo.simulation`): the truth's depth with disparity noise
// (SimulatedStereo) or textured renders through stereo matching (RenderedStereo). `truth_renderer` renders `truth`.
std::unique_ptr<FrameSource> make_simulated_head(Evaluator& truth_renderer, const World& truth,
                                                 const RobotDescription& robot, std::uint64_t seed, int pixel_stride);

class SimulatedRobot : public Robot {
 public:
  // `truth`, `robot` and `stereo` must outlive this. `navigation_step`: the cell size of the footprint map the
  // safety stop uses (the planner's, so that waypoints fall on cell centres).
  SimulatedRobot(const World& truth, const RobotDescription& robot, FrameSource& stereo,
                 const HeadConfiguration& start, double navigation_step);

  const RobotDescription& description() const override { return robot_; }
  RobotState state() const override;
  MotionResult execute(const Motion& motion) override;
  StereoFrame capture() override;

 private:
  const World& truth_;
  const RobotDescription& robot_;
  FrameSource& stereo_;
  double navigation_step_;
  std::optional<NavigationGrid> truth_navigation_;  // made at the first walk
  HeadConfiguration head_;
  std::optional<Pose> camera_;  // the last 6-DOF camera pose, while the head has not moved since
  double walked_ = 0;
};

}  // namespace vantage::robots
