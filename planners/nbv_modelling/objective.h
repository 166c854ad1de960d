// The evaluation function f_e of paper 001 (eq. 6–10) over a 6-DOF camera pose.
//
// Pose vector (what NEWUOA moves): (C_x, C_y, C_z, yaw, tilt, roll), metres and radians, turned into a pose by
// pose_from_pan_tilt(C, yaw, tilt, roll) (DESIGN.md's pan/tilt form: positive tilt looks down, roll about the
// optical axis). The paper bounds the rotations about the two horizontal axes and leaves the rotation about the
// vertical free; here Θ_x is the tilt and Θ_y the roll, and the yaw is free (the waist turns the head round).
// Metres and radians share one trust region: 0.1 is 10 cm or 5.7°, both a small move of the view.
#pragma once

#include "engine/evaluator.h"
#include "planners/nbv_modelling/modelling_parameters.h"

#include <array>
#include <cstdint>
#include <vector>

namespace vantage::planners::nbv_modelling {

using PoseVector = std::array<double, 6>;  // x, y, z, yaw, tilt, roll

Pose pose_from_vector(const PoseVector& v);
// The vector of a camera at `position` looking at `target`, roll 0 (tilt from the horizontal, yaw from +x).
PoseVector vector_looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// Eq. (6): K_v = (α v − μ)^p with α = 2/(hi − lo), μ = (hi + lo)/(hi − lo), so that α v − μ runs over [−1, 1]
// across the interval: K_v ≤ 1 inside (≈ 0 near the middle for a large even p) and grows as |·|^p outside.
double interval_penalty(double v, const Interval& interval, int p);
// Eq. (7) in the reading chosen by parameters.distance_form (see DistancePenaltyForm).
double distance_penalty(double distance_to_centre, const ObjectiveParameters& parameters);
// Eq. (8) when n_l ≥ N_lmin, else eq. (9); distance_to_cp = d(C, C_p), the distance to the closest earlier camera
// position from which landmarks were detected (0 when there is none yet).
double landmark_penalty(int n_l, double distance_to_cp, const ObjectiveParameters& parameters);

struct ObjectiveTerms {
  double k_cz = 0, k_tilt = 0, k_roll = 0, k_d = 0, k_l = 0;
  std::uint64_t n_up_px = 0;  // unknown pixels
  double n_up = 0;            // N_up normalised: unknown pixels / pixels of the rating image, in [0, 1]
  int n_l = 0;                // visible landmarks (ids with at least landmark_min_px pixels)
  bool valid = true;          // the engine could score the pose
  double f_e = 0;
};

// f_e = λ_z K_Cz + λ_x K_Θx + λ_y K_Θy + λ_d K_d + λ_l K_l − λ_n N_up (eq. 10), N_up normalised by the pixel
// count so that λ_n weighs the fraction of the image showing unknown voxels, independent of the rating image size.
// `detected_from`: earlier camera positions whose views detected landmarks.
ObjectiveTerms objective_terms(const PoseVector& v, const ViewCounts& counts, std::int64_t pixel_count,
                               const Eigen::Vector3d& grid_centre, const std::vector<Eigen::Vector3d>& detected_from,
                               const ObjectiveParameters& parameters);

}  // namespace vantage::planners::nbv_modelling
