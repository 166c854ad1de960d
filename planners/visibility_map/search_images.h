// PNG pictures of a search: the top-down map with the trajectory and p(v, t), and a horizontal slice of the
// visibility map as a heat map. Encoded in memory, for write_files_atomically.
#pragma once

#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/visibility_map.h"

#include <vector>

#include <string>

namespace vantage::planners::visibility_map {

// Per x, y column of the belief: occupied (dark), unknown (mid grey), free (light) in the body slice; the
// probability map as red (sqrt-scaled to its maximum); the true target outlined green; the trajectory blue.
std::string encode_top_down_png(const World& belief, const ProbabilityMap& probability,
                                const std::vector<Eigen::Vector2d>& trajectory,
                                const std::vector<Eigen::Vector3i>& true_target_voxels, int scale = 4);

// Σ over pan and tilt of the votes at camera height level `level`, black → red → yellow → white.
std::string encode_visibility_slice_png(const VisibilityMap& map, int level, int scale = 4);

}  // namespace vantage::planners::visibility_map
