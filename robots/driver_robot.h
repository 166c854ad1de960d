// A real robot (or anything that acts as one) behind a driver process: `vantage search|model --robot-driver
// 'COMMAND'` starts COMMAND through /bin/sh and talks to it in JSON lines, one request on its stdin, one reply on
// its stdout (protocol vantage-robot/1, README "Driving a real robot"):
//
//   → {"op":"hello","protocol":"vantage-robot/1","robot":"hrp2","start":HEAD}
//   ← {"ok":true,"head":HEAD}                                        where the robot is
//   → {"op":"move","head":HEAD,"path":[[x,y],…],"path_length":m}     or {"op":"move","camera":POSE}
//   ← {"ok":true,"reached":{"head":HEAD},"completed":true,"walked":m}  (completed false + "blocked":[x,y] on a stop)
//   → {"op":"capture","left_camera":POSE,"right_camera":POSE}        where the kinematics put the cameras
//   ← {"ok":true,"frame":{"left":PNG,"right":PNG,"labels":PNG?,"stamp":s,"left_camera":POSE?}}
//   → {"op":"bye"}                                                   (no reply; the driver exits)
//
// HEAD = {"x","y","z","pan_deg","tilt_deg","waist_deg"}; POSE = [x,y,z,qw,qx,qy,qz] (world_T_camera, OpenCV camera
// axes). Frame images are paths to rectified 8-bit grey PNGs at the head camera's size; they go through the same
// matching as every other stereo pair (robots/stereo_matching.h). `labels` (optional) is a raw label PNG of the
// left view (`vantage render --labels`: R = class, G = id >> 8, B = id & 255), what a recogniser reports; the
// frame's left_camera (optional) overrides the kinematics. A reply {"ok":false,"error":"…"} stops the run with
// that message.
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
  // error, or takes longer than `reply_timeout` to answer.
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
