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
//  - both cameras of the pair sit in known free voxels of the map.
// What the real PG adds and this check does not: static balance (the centre of mass over the support polygon,
// feet flat on the floor), self-collision and collision of arms/legs/torso with the object and the floor, the
// joint limits and torques of legs, hips and chest, the coupling between squatting depth and how far the head can
// lean forward, and the choice of a posture close to the current one.
#pragma once

#include "engine/world.h"
#include "planners/nbv_modelling/objective.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "robots/robot_description.h"

#include <string>
#include <vector>

namespace vantage::planners::nbv_modelling {

struct FeasibilityCheck {
  std::string violation;  // empty when feasible
  robots::HeadConfiguration configuration;
  double roll = 0;  // rad, about the optical axis
  bool feasible() const { return violation.empty(); }
};

FeasibilityCheck check_feasibility(const robots::RobotDescription& robot, const FeasibilityParameters& parameters,
                                   const Eigen::AlignedBox3d& grid, const World& belief, const Pose& left_pose);

// A dense sample of the feasible view space round the grid box: cameras on 36 bearings round the grid centre at
// horizontal distances of 1, 1.375 and 1.75 × objective.d_min (0.8, 1.1 and 1.4 m by default), at 4 heights from the squatting height to the walking height, each
// looking at 5 heights of the grid's vertical axis (bottom to top); the poses check_feasibility rejects on
// `world` are left out. What can be seen from some pose of it is what the robot can see at all.
std::vector<PoseVector> feasible_view_sample(const robots::RobotDescription& robot, const ModellingParameters& parameters,
                                             const World& world);

}  // namespace vantage::planners::nbv_modelling
