// A humanoid stereo head (paper 000's HRP-2): its description file, its kinematics and its limits.
//
// A head configuration is (x, y, z, pan, tilt, waist): (x, y) the body position on the floor, z the height of
// the optical centres, waist the torso yaw in the world, pan the head yaw relative to the torso, tilt the head
// pitch (positive looks down). The optical axis points along yaw = waist + pan, so the cameras follow
// pose_from_pan_tilt(head centre, waist + pan, tilt); the left camera sits baseline/2 to the left of the head
// centre (−x in the camera frame), the right one baseline/2 to the right.
#pragma once

#include "engine/camera.h"

#include <optional>
#include <string>
#include <vector>

namespace vantage::robots {

// StereoSGBM's parameters (cv::StereoSGBM::create), as the robot file's `stereo.matching:` block gives them.
// The defaults work on the OpenCV samples (Aloe) and on the simulated heads' rendered images.
struct StereoMatching {
  int min_disparity = 0;
  // A positive multiple of 16. A robot file without it gets the smallest that reaches stereo.min_depth
  // (f·b/num_disparities <= min_depth); one that gives too few is an error.
  int num_disparities = 64;
  int block_size = 5;        // odd, 1 … 31
  // Smoothness penalties; 0 = OpenCV's recommended 8·cn·block² and 32·cn·block² for one channel.
  int p1 = 0, p2 = 0;
  int uniqueness_ratio = 10;  // %
  int speckle_window_size = 100;  // px; 0 turns speckle filtering off
  int speckle_range = 2;          // disparity levels within a speckle
  int pre_filter_cap = 63;
  int disp12_max_diff = 1;  // OpenCV's own left-right check (px); -1 off
  // A second matching of the mirrored pair gives the right image's disparities; a left pixel is kept only when
  // the right pixel it lands on agrees within this many pixels. 0 (default) leaves the check to OpenCV's cheaper
  // disp12_max_diff, which on Aloe keeps 85 % density at 2.4 % bad pixels (the full check: 83 %, 1.5 %) for
  // half the time.
  double left_right_tolerance_px = 0.0;
  // sgbm: OpenCV's MODE_SGBM (5 directions, one thread); three_way: MODE_SGBM_3WAY (3 directions, parallel rows,
  // several times faster); full: MODE_HH (8 directions, full-width rows, slowest).
  enum class Mode { sgbm, three_way, full } mode = Mode::three_way;
};

// How the simulated head makes its frames.
enum class StereoSimulation {
  rendered_images,  // renders textured grey images from both cameras and matches them (robots/stereo_matching.h)
  truth_depth,      // the true depth with Gaussian disparity noise (robots/simulated_stereo.h): fast, no matching
};

struct StereoHead {
  Camera camera;            // intrinsics of both (rectified) cameras; near/far = min/max depth
  double baseline = 0.144;  // m
  double min_depth = 0.3, max_depth = 3.5;
  double disparity_noise_px = 0.3;  // σ_d, truth_depth simulation only
  StereoMatching matching;
  StereoSimulation simulation = StereoSimulation::truth_depth;
  // A `vantage calibrate` file the cameras came from (stereo.camera): raw images from this head are rectified
  // with it. Empty: the head's images are rectified already.
  std::string calibration_file;
};

// A depth camera on the head (a Kinect-class sensor), beside the stereo pair.
struct DepthSensor {
  Camera camera;           // its intrinsics; far = max_range
  double max_range = 2.5;  // m, the depth the sensor reports at most
  Eigen::Vector3d offset_in_head = Eigen::Vector3d::Zero();  // its optical centre in the head frame (camera axes)
};

struct RobotDescription {
  std::string name;
  StereoHead stereo;
  std::optional<DepthSensor> depth_sensor;
  double pan_min = 0, pan_max = 0, tilt_min = 0, tilt_max = 0, waist_min = 0, waist_max = 0;  // rad
  std::vector<double> camera_heights;  // [0] = walking height
  double body_radius = 0.25, body_height = 1.45;
  double recognition_min_range = 0.6, recognition_max_range = 2.6;
};

// A joint whose limits are equal is fixed (a rover's rig that cannot pan). `depth_sensor.camera` is a camera file
// (engine/camera_io.h) relative to the robot file.
// Throws InputError (file, YAML line, field, value, expected) for a missing, unknown or repeated key, a non-number,
// a range whose minimum is above its maximum, an empty height list, or a camera Camera::validate rejects.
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
// The right camera of a head whose left camera is at `left`: one baseline along the left camera's x.
Pose right_camera_of(const StereoHead& head, const Pose& left);

// Empty when the configuration respects the joint limits; otherwise which joint and by how much.
std::string limit_violation(const RobotDescription& robot, const HeadConfiguration& configuration);

// A camera with the stereo field of view at a smaller image size and with the recognition range, for rating
// candidate views (the counts scale with the field of view, not with the pixel count).
Camera rating_camera(const RobotDescription& robot, int width, int height);

}  // namespace vantage::robots
