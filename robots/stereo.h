// Stereo frames and where they come from. A FrameSource captures one frame from a stereo head whose cameras
// stand at given poses: the simulated head here (robots/simulated_stereo.h) renders the ground truth; recorded
// and live heads implement the same interface. Planners never see the source, only the frames the robot hands
// over (robots/robot.h) and what the map made of them (robots/map_update.h).
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <vector>

namespace vantage::robots {

struct StereoFrame {
  Pose left_pose;  // where the left camera was when the frame was taken
  std::vector<Eigen::Vector3d> points;         // triangulated hits, world frame
  std::vector<std::uint16_t> point_landmarks;  // per point: the landmark id a recogniser would report (0 = none);
                                               // simulated sources fill it from the ground truth
  std::vector<Eigen::Vector3d> free_directions;  // world-frame unit directions of rays without a match in range
  LabelImage left;                               // the left view (labels where the source knows them)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // One frame with the left and right cameras at these poses (the robot's kinematics say where they are).
  virtual StereoFrame capture(const Pose& left_pose, const Pose& right_pose) = 0;
};

}  // namespace vantage::robots
