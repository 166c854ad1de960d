#include "planners/nbv_modelling/feasibility.h"

#include "engine/error.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vantage::planners::nbv_modelling {

FeasibilityCheck check_feasibility(const robots::RobotDescription& robot, const FeasibilityParameters& p,
                                   const Eigen::AlignedBox3d& grid, const World& belief, const Pose& left_pose) {
  FeasibilityCheck check;
  const Eigen::Vector3d head = left_pose * Eigen::Vector3d(robot.stereo.baseline / 2, 0, 0);
  const Eigen::Vector3d axis = left_pose.linear().col(2);
  const double yaw = std::atan2(axis.y(), axis.x());
  const double tilt = std::asin(std::clamp(-axis.z(), -1.0, 1.0));
  // Roll: the angle from the level image x axis (pose_from_pan_tilt with roll 0) to the actual one.
  const Eigen::Vector3d level_x = pose_from_pan_tilt(head, yaw, tilt, 0.0).linear().col(0);
  const Eigen::Vector3d image_x = left_pose.linear().col(0);
  check.roll = std::atan2(level_x.cross(image_x).dot(axis), level_x.dot(image_x));
  check.configuration = {head.x(), head.y(), head.z(), 0.0, tilt, yaw};
  const double deg = 180 / std::numbers::pi;

  const double z_max = *std::max_element(robot.camera_heights.begin(), robot.camera_heights.end());
  if (head.z() < p.squat_camera_z - 1e-9 || head.z() > z_max + 1e-9) {
    check.violation = "head height " + quote_number(head.z()) + " m outside [" + quote_number(p.squat_camera_z) + ", " +
                      quote_number(z_max) + "] (squatting to walking height)";
    return check;
  }
  if (std::string v = robots::limit_violation(robot, check.configuration); !v.empty()) {
    check.violation = v;
    return check;
  }
  if (std::abs(check.roll) > p.roll_limit + 1e-9) {
    check.violation = "roll " + quote_number(check.roll * deg) + " deg beyond +-" + quote_number(p.roll_limit * deg);
    return check;
  }
  const Eigen::Vector2d foot = head.head<2>();
  const Eigen::Vector2d nearest = foot.cwiseMax(grid.min().head<2>()).cwiseMin(grid.max().head<2>());
  const double clearance = robot.body_radius + p.object_clearance;
  if ((foot - nearest).norm() < clearance) {
    check.violation = "body footprint " + quote_number((foot - nearest).norm()) + " m from the object's box, below " +
                      quote_number(clearance);
    return check;
  }
  const auto voxel = belief.voxel_at(left_pose.translation());
  if (!voxel) {
    check.violation = "camera outside the map";
    return check;
  }
  if (!belief.at(*voxel).is_free()) check.violation = "camera in a " + to_string(belief.at(*voxel).label) + " voxel";
  return check;
}

}  // namespace vantage::planners::nbv_modelling
