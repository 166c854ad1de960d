// A real robot (or anything that acts as one) behind a driver process: `vantage search|model --robot-driver
// 'COMMAND'` starts COMMAND through /bin/sh and talks to it in JSON lines, one request on its stdin, one reply on
// its stdout (protocol vantage-robot/1, README "Driving a real robot"):
//
//   → {"op":"hello","protocol":"vantage-robot/1","robot":"hrp2","start":HEAD}
//   ← {"ok":true,"head":HEAD}                                        where the robot is
//   → {"op":"move","head":HEAD,"path":[[x,y],…],"path_length":m}
//   ← {"ok":true,"reached":{"head":HEAD},"completed":true,"walked":m}  (completed false + "blocked":[x,y] on a stop)
//   → {"op":"move","camera":POSE}                                    a free left-camera pose (Motion::left_camera)
//   ← {"ok":true,"reached":{"camera":POSE},"completed":true,"walked":m}
//   → {"op":"capture","left_camera":POSE,"right_camera":POSE}        where the kinematics put the cameras
//   ← {"ok":true,"frame":{"left":PNG,"right":PNG,"labels":PNG?,"stamp":s,"left_camera":POSE?}}
//   → {"op":"bye"}                                                   (no reply; the driver exits)
//
// HEAD = {"x","y","z","pan_deg","tilt_deg","waist_deg"}; POSE = [x,y,z,qw,qx,qy,qz] (world_T_camera, OpenCV camera
// axes). A move reply says where the robot (or its left camera) ended up; a camera move may leave "reached" out,
// meaning the pose asked for. "completed" defaults to true and "walked" then to path_length (0 for a camera move);
// a stop short of the goal ("completed": false) must say how far it walked. Frame images are paths to rectified
// 8-bit grey PNGs at the head camera's size; they go through the same matching as every other stereo pair
// (robots/stereo_matching.h). `labels` (optional) is a raw label PNG of the left view (`vantage render --labels`:
// R = class, G = id >> 8, B = id & 255), what a recogniser reports; the frame's left_camera (optional) overrides
// the kinematics. A reply {"ok":false,"error":"…"} stops the run with that message.
//
// The driver runs in a process group of its own with the default SIGPIPE. A second after "bye" whatever is left
// of the group (the driver, or children it started) gets SIGTERM, and SIGKILL a second after that.
#pragma once

#include "robots/robot.h"

#include <chrono>
#include <memory>
#include <string>

namespace vantage::robots {

class DriverRobot : public Robot {
 public:
  // Starts the driver and says hello. `robot` must outlive this. Throws InputError (file "--robot-driver") when
  // the driver cannot start, exits, replies with something that is not a JSON line of the protocol, reports an
  // error, or takes longer than `reply_timeout` to answer. While any DriverRobot exists the process ignores SIGPIPE
  // (a write to a dead driver is then a reported error); the disposition from before comes back with the last one.
  DriverRobot(const std::string& command, const RobotDescription& robot, const HeadConfiguration& start,
              int pixel_stride = 2, std::chrono::milliseconds reply_timeout = std::chrono::seconds(60));
  ~DriverRobot() override;
  DriverRobot(const DriverRobot&) = delete;
  DriverRobot& operator=(const DriverRobot&) = delete;

  const RobotDescription& description() const override { return robot_; }
  RobotState state() const override;
  MotionResult execute(const Motion& motion) override;
  StereoFrame capture() override;

 private:
  struct Process;
  std::unique_ptr<Process> process_;
  const RobotDescription& robot_;
  int stride_;
  HeadConfiguration head_;
  std::optional<Pose> camera_;
  double walked_ = 0;
};

}  // namespace vantage::robots
