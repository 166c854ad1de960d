#include "robots/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vantage::robots {

Pose depth_sensor_pose(const RobotDescription& robot, const Pose& left_camera) {
  if (!robot.depth_sensor) throw std::logic_error("depth_sensor_pose: robot " + robot.name + " has no depth sensor");
  return left_camera * Eigen::Translation3d(robot.stereo.baseline / 2, 0, 0) *
         Eigen::Translation3d(robot.depth_sensor->offset_in_head);
}

StereoFrame capture_depth(Evaluator& truth_renderer, const DepthSensor& sensor, const Pose& sensor_pose, int stride,
                          double depth_noise, std::mt19937_64& rng) {
  // Every stride-th pixel's ray, rendered directly: the camera scaled by 1/stride samples exactly the rays of
  // pixels (i·stride, j·stride) of the full one.
  Camera camera = sensor.camera;
  const double s = std::max(1, stride);
  camera.width = (sensor.camera.width + stride - 1) / std::max(1, stride);
  camera.height = (sensor.camera.height + stride - 1) / std::max(1, stride);
  camera.fx /= s;
  camera.fy /= s;
  camera.cx /= s;
  camera.cy /= s;
  // Rendered from (almost) the optical centre: a renderer skips surfaces nearer than `near` and would report what
  // lies behind them, so that a wall too near for the sensor became a point beyond it and a free ray through it.
  // A surface nearer than the sensor's near limit is no return (neither a point nor a free ray), as on a Kinect.
  camera.near = 1e-3;
  const LabelImage image = truth_renderer.render(camera, sensor_pose);
  StereoFrame frame;
  frame.depth_pose = sensor_pose;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(camera.width) + std::size_t(i);
      const Eigen::Vector3d ray = camera.ray_direction(i, j);
      const double z = image.depths[k];
      if (std::isfinite(z) && z < sensor.camera.near) continue;
      if (!std::isfinite(z) || ray.norm() * z > sensor.max_range) {
        frame.free_directions.push_back((sensor_pose.linear() * ray).normalized());
        continue;
      }
      const double noisy_z = z + depth_noise * z * z * unit(rng);
      frame.points.push_back(sensor_pose * (ray * noisy_z));
      frame.point_landmarks.push_back(image.classes[k] == PixelClass::landmark ? image.landmark_ids[k] : 0);
    }
  return frame;
}

StereoWithDepth::StereoWithDepth(Evaluator& truth_renderer, const World& truth, const RobotDescription& robot,
                                 std::uint64_t seed, int pixel_stride, double depth_noise)
    : renderer_(truth_renderer), truth_(truth), robot_(robot), rng_(seed),
      stride_(std::max(1, pixel_stride)), depth_noise_(depth_noise) {
  if (!robot.depth_sensor) throw std::logic_error("StereoWithDepth: robot " + robot.name + " has no depth sensor");
}

StereoFrame StereoWithDepth::capture(const Pose& left_pose, const Pose& right_pose) {
  // The pair for odometry only: the map comes from the depth camera, so no dense matching.
  LabelImage labels;
  const StereoImages pair = render_stereo_pair(renderer_, truth_, robot_.stereo, left_pose, right_pose, &labels);
  StereoFrame frame = capture_depth(renderer_, *robot_.depth_sensor, depth_sensor_pose(robot_, left_pose), stride_,
                                    depth_noise_, rng_);
  frame.left_pose = left_pose;
  frame.left = std::move(labels);
  frame.left_grey = pair.left;
  frame.right_grey = pair.right;
  return frame;
}

}  // namespace vantage::robots
