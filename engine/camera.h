// Pinhole cameras and poses, in the conventions of DESIGN.md.
//
// Camera frame as in OpenCV: x right, y down, z along the optical axis. A pose is world_T_camera.
// Pixel (i, j) samples the ray through image point (i, j): camera-frame direction ((i − cx)/fx, (j − cy)/fy, 1)
// for a pinhole, and for a distorted camera the direction (x, y, 1) whose normalised point (x, y) the lens maps
// onto ((i − cx)/fx, (j − cy)/fy) (the model of ROS camera_info and OpenCV). With that unnormalised direction the
// ray parameter t equals the depth (camera z), so near/far are depths, as in OpenGL, and the range of a hit is
// t · |direction|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace vantage {

using Pose = Eigen::Isometry3d;  // world_T_camera

// The lens distortion of a raw (unrectified) image, on normalised image coordinates (x, y) = (X/Z, Y/Z):
// - plumb_bob (OpenCV's default model, k1 k2 p1 p2 k3): with r² = x² + y² and a = 1 + k1 r² + k2 r⁴ + k3 r⁶,
//   x' = a x + 2 p1 x y + p2 (r² + 2 x²),  y' = a y + p1 (r² + 2 y²) + 2 p2 x y;
// - equidistant (cv::fisheye, k1 k2 k3 k4): with θ = atan r and θ' = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),
//   (x', y') = (θ' / r) (x, y).
// A lens maps the rays within its valid radius (below the first radius where the radial map stops growing) one
// to one onto the image; Camera::validate requires every pixel of the image to lie within it.
enum class DistortionModel : std::uint8_t { none, plumb_bob, equidistant };

class Distortion {
 public:
  Distortion() = default;  // none
  // coefficients: plumb_bob k1 k2 p1 p2 k3; equidistant k1 k2 k3 k4 and a 0. Finds the valid radius.
  Distortion(DistortionModel model, const std::array<double, 5>& coefficients);
  DistortionModel model() const { return model_; }
  const std::array<double, 5>& coefficients() const { return coefficients_; }
  // The largest undistorted radius r = |(x, y)| that the lens maps one to one (infinity for none).
  double valid_radius() const { return valid_radius_; }
  // equidistant: the same limit as an angle θ (atan of the valid radius).
  double valid_angle() const { return valid_angle_; }
  friend bool operator==(const Distortion&, const Distortion&) = default;

 private:
  DistortionModel model_ = DistortionModel::none;
  std::array<double, 5> coefficients_{};
  double valid_radius_ = std::numeric_limits<double>::infinity();
  double valid_angle_ = 1.5707963267948966;
};

// "none", "plumb_bob", "equidistant".
std::string distortion_model_name(DistortionModel model);
// The coefficients a model uses: plumb_bob 5 (k1 k2 p1 p2 k3), equidistant 4 (k1 k2 k3 k4), none 0.
std::size_t distortion_coefficient_count(DistortionModel model);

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

  Distortion distortion;  // none for a pinhole (a rectified image)

  std::int64_t pixel_count() const { return std::int64_t(width) * height; }
  bool distorted() const { return distortion.model() != DistortionModel::none; }
  // The ray through image point (i, j), with unit z (see above). For a distorted camera this inverts the lens
  // by Newton's method to double precision; callers that need every pixel's ray once per camera keep them.
  Eigen::Vector3d ray_direction(double i, double j) const {
    if (!distorted()) return {(i - cx) / fx, (j - cy) / fy, 1.0};
    return distorted_ray_direction(i, j);
  }
  // Where a camera-frame point in front of the camera (z > 0) appears in the image, in pixel coordinates; nullopt
  // for a distorted camera when the point lies beyond the lens's valid radius (it is in no pixel of the image).
  // For a pinhole this is the plain division, inline: the volumetric counts project every candidate voxel.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point) const {
    if (distorted()) return project_through_lens(point);
    return Eigen::Vector2d(fx * point.x() / point.z() + cx, fy * point.y() / point.z() + cy);
  }
  // The lens's map from undistorted to distorted normalised coordinates (the identity for a pinhole).
  Eigen::Vector2d distort(const Eigen::Vector2d& normalised) const;

  // Throws InputError (with `source` as the file) when a field is out of its domain.
  void validate(const std::string& source = "") const;
  friend bool operator==(const Camera&, const Camera&) = default;

 private:
  Eigen::Vector3d distorted_ray_direction(double i, double j) const;
  std::optional<Eigen::Vector2d> project_through_lens(const Eigen::Vector3d& point) const;
  void validate_lens(const std::string& source) const;
};

// The box [x_min, x_max] × [y_min, y_max] of normalised image coordinates that contains every ray through the
// image rectangle [−½ − margin, W − ½ + margin] × [−½ − margin, H − ½ + margin] (pixels). Exact for a pinhole; for a
// distorted camera taken from the rectangle's border sampled every ⅛ pixel and widened by one more pixel's worth,
// so that it is a safe bound for culling (never for the exact in-image test, which is Camera::project's).
struct NormalisedBounds {
  double x_min, x_max, y_min, y_max;
};
NormalisedBounds normalised_image_bounds(const Camera& camera, double margin_px = 0.0);

// Optical axis (cos tilt·cos pan, cos tilt·sin pan, −sin tilt): positive tilt looks down; the image x axis stays
// horizontal; roll turns the image about the optical axis. Angles in radians.
Pose pose_from_pan_tilt(const Eigen::Vector3d& position, double pan, double tilt, double roll = 0.0);

// Orientation of a camera at `position` looking at `target` with the image x axis horizontal.
Pose pose_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// A quaternion (w, x, y, z) must be finite and unit length within this tolerance to be accepted as a rotation.
inline constexpr double kUnitQuaternionTolerance = 1e-3;

}  // namespace vantage
