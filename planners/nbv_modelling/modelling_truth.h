// The simulation's side of object modelling: the belief the robot starts with (the room known, the grid box
// round the object unknown) and the judge that holds the final belief against the true object (the episode's
// OutcomeScorer). The planner never includes this file.
#pragma once

#include "planners/episode.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "robots/robot_description.h"

#include <cstdint>
#include <vector>

namespace vantage::planners::nbv_modelling {

// The truth outside the grid box (the robot knows the room), unknown inside it. Landmarks of the truth are not
// known to the robot: they become occupied.
World initial_belief(const World& truth, const ModellingParameters& parameters);

// The belief held against the true object's surface: the truth's solid voxels of the grid box with a free
// 6-neighbour. Stereo places a surface within its depth noise (σ_z ≈ 1 cm at 1.2 m for the HRP-2 head), so a
// true surface voxel counts as observed when the belief holds a solid voxel at it or one voxel off it along the
// normal of one of its open faces (out through the face, or in behind it unless that voxel is surface too: the
// far side of a part two voxels thick is not seen by seeing the near side), as reconstruction benchmarks count
// a true point as covered when a measured point lies within a registration distance; the exact-voxel share is
// reported beside it.
//
// Part of a true surface no feasible view can see (a chair seat's underside from a standing humanoid's head, a
// gap one voxel wide): observable_surface() finds the true surface voxels that a noise-free head sees from a
// dense sample of the feasible view space, and coverage of that observable surface is reported beside.
struct TrueCoverage {
  std::int64_t surface_voxels = 0;
  std::int64_t observable_voxels = 0;    // of them, seen by some feasible noise-free view
  std::int64_t observed_observable = 0;  // of those, observed (within one voxel)
  std::int64_t observed = 0;        // belief solid within one voxel along an open face's normal
  std::int64_t observed_exact = 0;  // belief solid at the voxel itself
  std::int64_t missed_unknown = 0;  // not observed and still unknown in the belief (the rest not observed: free)
  std::int64_t falsely_occupied = 0;  // belief solid where the truth is free
  std::int64_t false_surface = 0;     // of those, with no true solid voxel among their 26 neighbours
  double fraction() const { return surface_voxels > 0 ? double(observed) / double(surface_voxels) : 0.0; }
  double exact_fraction() const { return surface_voxels > 0 ? double(observed_exact) / double(surface_voxels) : 0.0; }
  double observable_fraction() const {
    return observable_voxels > 0 ? double(observed_observable) / double(observable_voxels) : 0.0;
  }
};

// The true surface voxels of the grid box that the robot's head camera (at half its resolution) sees, noise-free,
// from some pose of feasible_view_sample() (feasibility.h) on the truth. The hit voxel of a pixel is the one a
// quarter voxel beyond its depth along its ray. A flag per voxel of `truth` (World::voxel_index), set for the
// seen surface voxels.
std::vector<std::uint8_t> observable_surface(Evaluator& truth_renderer, const World& truth,
                                             const robots::RobotDescription& robot, const ModellingParameters& parameters);

class ModellingScorer : public OutcomeScorer {
 public:
  // `observable`: observable_surface()'s flags (empty: observable_voxels stays 0).
  ModellingScorer(const World& truth, const ModellingParameters& parameters, std::vector<std::uint8_t> observable = {});
  TrueCoverage coverage(const World& belief) const;
  // true_surface_voxels, observed_true_surface (within one voxel), observed_true_surface_exact,
  // observable_surface_voxels, observed_observable_surface, missed_unknown_voxels, falsely_occupied_voxels,
  // false_surface_voxels.
  nlohmann::json score(const nlohmann::json& outcome, const robots::BeliefMap& map) const override;

 private:
  const World& truth_;
  Eigen::Vector3i lo_, hi_;
  bool observed_within_one_voxel(const World& belief, const Eigen::Vector3i& v) const;
  std::vector<Eigen::Vector3i> surface_;  // the true surface voxels
  std::vector<std::uint8_t> observable_;  // of them, whether observable (empty: not known)
};

}  // namespace vantage::planners::nbv_modelling
