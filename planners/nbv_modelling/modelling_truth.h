// The simulation's side of object modelling: the belief the robot starts with (the room known, the grid box
// round the object unknown) and the judge that holds the final belief against the true object (the episode's
// OutcomeScorer). The planner never includes this file.
#pragma once

#include "planners/episode.h"
#include "planners/nbv_modelling/modelling_parameters.h"

namespace vantage::planners::nbv_modelling {

// The truth outside the grid box (the robot knows the room), unknown inside it. Landmarks of the truth are not
// known to the robot: they become occupied.
World initial_belief(const World& truth, const ModellingParameters& parameters);

class ModellingScorer : public OutcomeScorer {
 public:
  ModellingScorer(const World& truth, const ModellingParameters& parameters);
  // true_surface_voxels: the truth's solid voxels of the grid box with a free 6-neighbour;
  // observed_true_surface: the share of them the belief holds as solid; falsely_occupied_voxels: the belief's
  // solid voxels of the box that are free in the truth.
  nlohmann::json score(const nlohmann::json& outcome, const robots::BeliefMap& map) const override;

 private:
  const World& truth_;
  Eigen::Vector3i lo_, hi_;
};

}  // namespace vantage::planners::nbv_modelling
