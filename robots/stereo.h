// Stereo frames and where they come from. A FrameSource captures one frame from a stereo head whose cameras
// stand at given poses: the simulated head here (robots/simulated_stereo.h) renders the ground truth; recorded
// and live heads implement the same interface. Planners never see the source, only the frames the robot hands
// over (robots/robot.h) and what the map made of them (robots/map_update.h).
#pragma once

#include "engine/evaluator.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace vantage::robots {

struct StereoFrame {
  Pose left_pose;  // where the left camera was when the frame was taken
  // Where the points' and free rays' sensor was when it is not the left camera (a depth camera beside the pair,
  // robots/depth_camera.h): the map update starts their rays there.
  std::optional<Pose> depth_pose;
  std::vector<Eigen::Vector3d> points;         // triangulated hits, world frame
  std::vector<std::uint16_t> point_landmarks;  // per point: the landmark id a recogniser would report (0 = none);
                                               // simulated sources fill it from the ground truth
  std::vector<Eigen::Vector3d> free_directions;  // world-frame unit directions of rays without a match in range
  LabelImage left;                               // the left view (labels where the source knows them)
  // The images the frame was matched from, where the source has them (rendered or real stereo; not the
  // truth-depth simulation): what visual odometry (robots/visual_odometry.h) tracks features in.
  cv::Mat left_grey, right_grey;  // 8-bit, rectified
  // (u, v, disparity) of the corners the robot's visual odometry tracks in the left image, in px (empty without
  // visual odometry): the points whose visibility paper 003's planner predicts.
  std::vector<Eigen::Vector3d> tracked_features;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // One frame with the left and right cameras at these poses (the robot's kinematics say where they are).
  virtual StereoFrame capture(const Pose& left_pose, const Pose& right_pose) = 0;
};

}  // namespace vantage::robots
