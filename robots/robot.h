// A robot as the planners see it: where its head and cameras are, a motion it is asked to make (and where it
// really ended, which a safety stop can change), and the stereo frames it captures. The simulated robot
// (robots/simulated_robot.h) implements it over the ground truth; a real robot implements the same interface
// through its driver, and planners cannot tell the two apart.
#pragma once

#include "robots/robot_description.h"
#include "robots/stereo.h"

#include <optional>
#include <vector>

namespace vantage::robots {

struct Motion {
  HeadConfiguration head;  // the configuration to end in ((x, y) the base position on the floor)
  // Base waypoints (world x, y), the current position first and the goal last; none or one: no walk.
  std::vector<Eigen::Vector2d> path;
  double path_length = 0;  // m, as planned
  // A free 6-DOF left-camera pose instead of the head's pan/tilt form (paper 001's camera pose, reached by a
  // whole-body posture the planner has checked); `head` and `path` are then ignored.
  std::optional<Pose> left_camera;
};

struct MotionResult {
  bool completed = true;  // false: stopped short of the goal (a safety stop), with the planned head
  double walked = 0;      // m
  std::optional<Eigen::Vector2d> blocked;  // the waypoint the robot could not enter
};

struct RobotState {
  HeadConfiguration head;
  Pose left_camera = Pose::Identity();
  double walked = 0;  // m since the start
  bool localised = true;  // false once the robot's own localisation (robots/visual_odometry.h) has failed
};

class Robot {
 public:
  virtual ~Robot() = default;
  virtual const RobotDescription& description() const = 0;
  virtual RobotState state() const = 0;
  virtual MotionResult execute(const Motion& motion) = 0;
  // A stereo frame from where the cameras are now.
  virtual StereoFrame capture() = 0;
};

}  // namespace vantage::robots
