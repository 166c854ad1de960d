#include "robots/simulated_stereo.h"

#include <algorithm>
#include <cmath>

namespace vantage::robots {

SimulatedStereo::SimulatedStereo(Evaluator& truth_renderer, const RobotDescription& robot, std::uint64_t seed,
                                 int pixel_stride)
    : renderer_(truth_renderer), robot_(robot), rng_(seed), stride_(std::max(1, pixel_stride)) {}

StereoFrame SimulatedStereo::capture(const Pose& left_pose, const Pose& right_pose) {
  const Camera& camera = robot_.stereo.camera;
  StereoFrame frame;
  frame.left_pose = left_pose;
  frame.left = renderer_.render(camera, frame.left_pose);
  const LabelImage right = renderer_.render(camera, right_pose);
  const Pose right_from_left = right_pose.inverse() * frame.left_pose;
  const double fb = camera.fx * robot_.stereo.baseline;
  std::normal_distribution<double> noise(0.0, robot_.stereo.disparity_noise_px);
  // A match needs the right camera to see the same surface: its depth there must agree within this.
  const double match_tolerance = 0.05;
  for (int j = 0; j < camera.height; j += stride_) {
    for (int i = 0; i < camera.width; i += stride_) {
      const std::size_t k = std::size_t(j) * camera.width + i;
      const double z = frame.left.depths[k];
      const Eigen::Vector3d ray = camera.ray_direction(i, j);
      if (!std::isfinite(z)) {
        frame.free_directions.push_back((frame.left_pose.linear() * ray).normalized());
        continue;
      }
      const Eigen::Vector3d in_right = right_from_left * (ray * z);
      const int u = int(std::lround(camera.fx * in_right.x() / in_right.z() + camera.cx));
      const int v = int(std::lround(camera.fy * in_right.y() / in_right.z() + camera.cy));
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
      const double right_depth = right.depths[std::size_t(v) * camera.width + u];
      if (!std::isfinite(right_depth) || std::abs(right_depth - in_right.z()) > match_tolerance) continue;
      const double disparity = fb / z + noise(rng_);
      if (!(disparity > 0)) continue;
      const double noisy_z = fb / disparity;
      if (noisy_z < robot_.stereo.min_depth || noisy_z > robot_.stereo.max_depth) continue;
      frame.points.push_back(frame.left_pose * (ray * noisy_z));
      frame.point_landmarks.push_back(frame.left.classes[k] == PixelClass::landmark ? frame.left.landmark_ids[k] : 0);
    }
  }
  return frame;
}

}  // namespace vantage::robots
