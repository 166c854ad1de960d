// A simplified kinematic check of a camera pose for the humanoid, standing in for paper 001's whole-body
// posture generator (PG).
//
// The left-camera pose is turned into a head configuration: the head centre half a baseline to the camera's
// right, the torso (waist) facing the view's yaw with the neck pan at 0 (HRP-2's waist turns through ±180°, so
// any yaw is reachable that way), the neck tilt = the view's tilt, and the body standing under the head.
// Feasible when
//  - the head height lies between the squatting height (parameter) and the walking height (the highest of the
//    robot's camera_heights): legs and squat are not modelled beyond this range;
//  - the neck pan/tilt and the waist respect robots/hrp2.yaml's limits (robots::limit_violation);
//  - |roll| is below the lean the body can give the head (HRP-2's neck has no roll joint);
//  - the body's footprint (radius from the robot file plus a clearance) stays off the object's grid box;
//  - the camera sits in a known free voxel of the map.
// What the real PG adds and this check does not: static balance (the centre of mass over the support polygon,
// feet flat on the floor), self-collision and collision of arms/legs/torso with the object and the floor, the
// joint limits and torques of legs, hips and chest, the coupling between squatting depth and how far the head can
// lean forward, and the choice of a posture close to the current one.
#pragma once

#include "engine/world.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "robots/robot_description.h"

#include <string>

namespace vantage::planners::nbv_modelling {

struct FeasibilityCheck {
  std::string violation;  // empty when feasible
  robots::HeadConfiguration configuration;
  double roll = 0;  // rad, about the optical axis
  bool feasible() const { return violation.empty(); }
};

FeasibilityCheck check_feasibility(const robots::RobotDescription& robot, const FeasibilityParameters& parameters,
                                   const Eigen::AlignedBox3d& grid, const World& belief, const Pose& left_pose);

}  // namespace vantage::planners::nbv_modelling
