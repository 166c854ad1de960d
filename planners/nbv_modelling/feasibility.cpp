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
  // Both cameras of the pair: the right one sits a baseline along the left one's x axis.
  for (const auto& [name, centre] : {std::pair<const char*, Eigen::Vector3d>{"camera", left_pose.translation()},
                                     {"right camera", robots::right_camera_of(robot.stereo, left_pose).translation()}}) {
    const auto voxel = belief.voxel_at(centre);
    if (!voxel) {
      check.violation = std::string(name) + " outside the map";
      return check;
    }
    if (!belief.at(*voxel).is_free()) {
      check.violation = std::string(name) + " in a " + to_string(belief.at(*voxel).label) + " voxel";
      return check;
    }
  }
  return check;
}

std::vector<PoseVector> feasible_view_sample(const robots::RobotDescription& robot, const ModellingParameters& parameters,
                                             const World& world) {
  const Eigen::AlignedBox3d& grid = parameters.grid;
  const Eigen::Vector3d g = parameters.grid_centre();
  const double lowest = parameters.feasibility.squat_camera_z;
  const double highest = *std::max_element(robot.camera_heights.begin(), robot.camera_heights.end());
  std::vector<PoseVector> views;
  for (int b = 0; b < 36; ++b)
    for (const double distance_factor : {1.0, 1.375, 1.75})
      for (int h = 0; h < 4; ++h)
        for (int a = 0; a < 5; ++a) {
          const double bearing = b * std::numbers::pi / 18;
          const double distance = parameters.objective.d_min * distance_factor;
          const Eigen::Vector3d camera(g.x() + distance * std::cos(bearing), g.y() + distance * std::sin(bearing),
                                       lowest + (highest - lowest) * h / 3.0);
          const Eigen::Vector3d aim(g.x(), g.y(), grid.min().z() + (grid.max().z() - grid.min().z()) * a / 4.0);
          const PoseVector view = vector_looking_at(camera, aim);
          if (check_feasibility(robot, parameters.feasibility, grid, world, pose_from_vector(view)).feasible())
            views.push_back(view);
        }
  return views;
}

}  // namespace vantage::planners::nbv_modelling
