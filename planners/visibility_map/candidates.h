// The candidate views of one plan of the object search (paper 000's chain, with our additions):
// local maxima of the visibility map masked to the configurations the robot can take now → the cap by votes →
// plus the reachable configurations that best see draws from p (add_probable_candidates in candidates.cpp).
#pragma once

#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/search_parameters.h"
#include "planners/visibility_map/visibility_map.h"
#include "robots/navigation.h"

#include <vector>

namespace vantage::planners::visibility_map {

// p(c | v) (eq. 1) at the range of each entry of the visibility look-up table, per voxel layer as the table.
std::vector<std::vector<float>> lut_detection_weights(const VisibilityMap& map, const DetectorModel& model);

// `nf` is the navigation function from the robot's cell over `nav`; `view` the number of views so far (it
// moves the systematic sample of p from plan to plan).
CandidateSet plan_candidates(const VisibilityMap& map, const World& belief, const robots::NavigationGrid& nav,
                             const std::vector<double>& nf, const ProbabilityMap& probability,
                             const std::vector<std::vector<float>>& lut_detection_weight, const SearchParameters& p,
                             int view);

// Every configuration of the robot's own x, y cell (the fallback when nothing else can be reached: look
// around from here).
std::vector<Candidate> candidates_here(const VisibilityMap& map, const Eigen::Vector2d& xy);

}  // namespace vantage::planners::visibility_map
