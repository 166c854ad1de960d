// The simulation's side of an object search: where the target really is, and the judge that holds the
// planner's answer against it (the episode's OutcomeScorer). The planner never includes this file.
#pragma once

#include "planners/episode.h"
#include "planners/visibility_map/search_parameters.h"

#include <vector>

namespace vantage::planners::visibility_map {

// The truth's voxels of the target landmark; throws InputError (field target_id) when the scene has none.
std::vector<Eigen::Vector3i> target_voxels(const World& truth, int target_id);

// Throws InputError (field start_x) when the start position is not free space in the truth.
void check_start_in_free_space(const World& truth, const robots::RobotDescription& robot, const SearchParameters& p);

class SearchScorer : public OutcomeScorer {
 public:
  SearchScorer(const World& truth, int target_id);
  // found_at_truth: found with the most probable voxel within one voxel of a true target voxel;
  // estimate_error_m: from the estimate to the nearest target voxel centre.
  nlohmann::json score(const nlohmann::json& outcome, const robots::BeliefMap& map) const override;
  const std::vector<Eigen::Vector3i>& targets() const { return targets_; }

 private:
  const World& truth_;
  std::vector<Eigen::Vector3i> targets_;
};

}  // namespace vantage::planners::visibility_map
