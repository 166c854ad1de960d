// A humanoid stereo head (paper 000's HRP-2): its description file, its kinematics and its limits.
//
// A head configuration is (x, y, z, pan, tilt, waist): (x, y) the body position on the floor, z the height of
// the optical centres, waist the torso yaw in the world, pan the head yaw relative to the torso, tilt the head
// pitch (positive looks down). The optical axis points along yaw = waist + pan, so the cameras follow
// pose_from_pan_tilt(head centre, waist + pan, tilt); the left camera sits baseline/2 to the left of the head
// centre (−x in the camera frame), the right one baseline/2 to the right.
#pragma once

#include "engine/camera.h"

#include <string>
#include <vector>

namespace vantage::robots {

struct StereoHead {
  Camera camera;            // intrinsics of both (rectified) cameras; near/far = min/max depth
  double baseline = 0.144;  // m
  double min_depth = 0.3, max_depth = 3.5;
  double disparity_noise_px = 0.3;  // σ_d
};

struct RobotDescription {
  std::string name;
  StereoHead stereo;
  double pan_min = 0, pan_max = 0, tilt_min = 0, tilt_max = 0, waist_min = 0, waist_max = 0;  // rad
  std::vector<double> camera_heights;  // [0] = walking height
  double body_radius = 0.25, body_height = 1.45;
  double recognition_min_range = 0.6, recognition_max_range = 2.6;
};

// Throws InputError (file, YAML line, field, value, expected) for a missing, unknown or repeated key, a non-number,
// a range whose minimum is not below its maximum, an empty height list, or a camera Camera::validate rejects.
RobotDescription load_robot(const std::string& path);

struct HeadConfiguration {
  double x = 0, y = 0, z = 0, pan = 0, tilt = 0, waist = 0;
};

// Wraps an angle into [−π, π).
double wrap_angle(double angle);

// The head centre between the two optical centres.
Pose head_pose(const HeadConfiguration& configuration);
Pose left_camera_pose(const RobotDescription& robot, const HeadConfiguration& configuration);
Pose right_camera_pose(const RobotDescription& robot, const HeadConfiguration& configuration);

// Empty when the configuration respects the joint limits; otherwise which joint and by how much.
std::string limit_violation(const RobotDescription& robot, const HeadConfiguration& configuration);

// A camera with the stereo field of view at a smaller image size and with the recognition range, for rating
// candidate views (the counts scale with the field of view, not with the pixel count).
Camera rating_camera(const RobotDescription& robot, int width, int height);

}  // namespace vantage::robots
