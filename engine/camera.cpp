#include "engine/camera.h"

#include "engine/error.h"

#include <algorithm>
#include <cmath>

namespace vantage {

void Camera::validate(const std::string& source) const {
  auto need = [&](bool ok, const char* field, double value, const char* expected) {
    if (!ok) throw InputError(source, 0, field, quote_number(value), expected);
  };
  constexpr int kMaxSide = 16384;
  need(width >= 1 && width <= kMaxSide, "width", width, "an image width of 1 to 16384 pixels");
  need(height >= 1 && height <= kMaxSide, "height", height, "an image height of 1 to 16384 pixels");
  need(std::isfinite(fx) && fx > 0, "fx", fx, "a finite positive focal length in pixels");
  need(std::isfinite(fy) && fy > 0, "fy", fy, "a finite positive focal length in pixels");
  need(std::isfinite(cx), "cx", cx, "a finite principal point");
  need(std::isfinite(cy), "cy", cy, "a finite principal point");
  // What the ray casters can represent: pixel rays are float directions ((i − cx)/fx, (j − cy)/fy, 1). Beyond
  // 1e6 px a pixel's step in direction (1e-6) nears float's resolution (6e-8) and neighbouring pixels merge; a
  // slope beyond 1e4 (a half field of view past 89.99°) is no lens, and Embree refuses rays far beyond it.
  constexpr double kMaxFocal = 1e6, kMaxSlope = 1e4;
  need(fx <= kMaxFocal, "fx", fx, "a focal length of at most 1e6 pixels");
  need(fy <= kMaxFocal, "fy", fy, "a focal length of at most 1e6 pixels");
  const double slope_x = std::max(std::abs(0 - cx), std::abs(width - 1 - cx)) / fx;
  const double slope_y = std::max(std::abs(0 - cy), std::abs(height - 1 - cy)) / fy;
  need(slope_x <= kMaxSlope, "fx", fx,
       "a focal length for which every pixel ray is within 89.99 deg of the optical axis (|i - cx| / fx <= 1e4)");
  need(slope_y <= kMaxSlope, "fy", fy,
       "a focal length for which every pixel ray is within 89.99 deg of the optical axis (|j - cy| / fy <= 1e4)");
  need(std::isfinite(near) && near >= 0, "near", near, "a finite depth >= 0");
  need(!std::isnan(far) && far > near, "far", far, "a depth greater than near");
  need(std::isfinite(min_range) && min_range >= 0, "min_range", min_range, "a finite range >= 0");
  need(!std::isnan(max_range) && max_range > min_range, "max_range", max_range, "a range greater than min_range");
}

Pose pose_from_pan_tilt(const Eigen::Vector3d& position, double pan, double tilt, double roll) {
  const Eigen::Vector3d forward(std::cos(tilt) * std::cos(pan), std::cos(tilt) * std::sin(pan), -std::sin(tilt));
  // Image x axis horizontal (to the right of the view direction), image y completes the right-handed frame.
  const Eigen::Vector3d right(std::sin(pan), -std::cos(pan), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d rotation;
  rotation.col(0) = right;
  rotation.col(1) = down;
  rotation.col(2) = forward;
  Pose pose = Pose::Identity();
  pose.linear() = rotation * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = position;
  return pose;
}

Pose pose_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = target - position;
  const double pan = std::atan2(d.y(), d.x());
  const double tilt = -std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return pose_from_pan_tilt(position, pan, tilt);
}

}  // namespace vantage
