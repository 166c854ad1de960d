// Pinhole cameras and poses, in the conventions of DESIGN.md.
//
// Camera frame as in OpenCV: x right, y down, z along the optical axis. A pose is world_T_camera.
// Pixel (i, j) samples the ray through image point (i, j): camera-frame direction ((i − cx)/fx, (j − cy)/fy, 1).
// With that unnormalised direction the ray parameter t equals the depth (camera z), so near/far are depths, as
// in OpenGL, and the range of a hit is t · |direction|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <string>

namespace vantage {

using Pose = Eigen::Isometry3d;  // world_T_camera

struct Camera {
  int width = 160;
  int height = 120;
  double fx = 140.0, fy = 140.0;  // focal lengths in pixels
  double cx = 79.5, cy = 59.5;    // principal point, pixel centres at integer coordinates
  double near = 0.05;             // depth (m) below which surfaces are ignored
  double far = 100.0;             // depth (m) beyond which a ray is background
  // Recognition range (Euclidean, m): hits outside it count as out_of_range.
  double min_range = 0.0;
  double max_range = std::numeric_limits<double>::infinity();

  std::int64_t pixel_count() const { return std::int64_t(width) * height; }
  Eigen::Vector3d ray_direction(double i, double j) const { return {(i - cx) / fx, (j - cy) / fy, 1.0}; }

  // Throws InputError (with `source` as the file) when a field is out of its domain.
  void validate(const std::string& source = "") const;
  friend bool operator==(const Camera&, const Camera&) = default;
};

// Optical axis (cos tilt·cos pan, cos tilt·sin pan, −sin tilt): positive tilt looks down; the image x axis stays
// horizontal; roll turns the image about the optical axis. Angles in radians.
Pose pose_from_pan_tilt(const Eigen::Vector3d& position, double pan, double tilt, double roll = 0.0);

// Orientation of a camera at `position` looking at `target` with the image x axis horizontal.
Pose pose_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// A quaternion (w, x, y, z) must be finite and unit length within this tolerance to be accepted as a rotation.
inline constexpr double kUnitQuaternionTolerance = 1e-3;

}  // namespace vantage
