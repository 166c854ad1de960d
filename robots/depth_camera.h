// A simulated depth camera (a Kinect-class sensor beside the stereo pair, the robot file's `depth_sensor`), and the
// head that carries both: the stereo pair rendered with its texture (robots/rendered_stereo.h), for visual
// odometry, and the depth camera's points, for the map — as paper 003's rover maps with its Kinect and localises
// with its stereo rig.
#pragma once

#include "robots/rendered_stereo.h"

#include <random>

namespace vantage::robots {

// Where the depth sensor is when the left stereo camera is at `left_camera` (its offset is in the head frame, the
// head midway between the cameras).
Pose depth_sensor_pose(const RobotDescription& robot, const Pose& left_camera);

// The sensor's view of the truth from `sensor_pose`: every `stride`-th pixel with a surface within max_range (and
// beyond the camera's near limit: nearer is no return) a point (depth noise σ_z = depth_noise·z², the quadratic growth of structured-light sensors), every other one a
// free ray. The frame's depth_pose is set; left_pose is left for the caller.
StereoFrame capture_depth(Evaluator& truth_renderer, const DepthSensor& sensor, const Pose& sensor_pose, int stride,
                          double depth_noise, std::mt19937_64& rng);

// A FrameSource whose frames carry the rendered stereo images (for odometry) and the depth camera's points and
// free rays (for the map).
class StereoWithDepth : public FrameSource {
 public:
  // All arguments must outlive this; `robot` must have a depth_sensor.
  StereoWithDepth(Evaluator& truth_renderer, const World& truth, const RobotDescription& robot, std::uint64_t seed,
                  int pixel_stride, double depth_noise = 0.002);
  StereoFrame capture(const Pose& left_pose, const Pose& right_pose) override;

 private:
  Evaluator& renderer_;
  const World& truth_;
  const RobotDescription& robot_;
  std::mt19937_64 rng_;
  int stride_;
  double depth_noise_;
};

}  // namespace vantage::robots
