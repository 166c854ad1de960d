// PNG pictures of a search (engine/figure.h: axes in metres, a scale bar, a colour bar and a legend of every mark):
// the top-down map with the trajectory and p(v, t), and a horizontal slice of the visibility map as a heat map.
// Encoded in memory, for write_files_atomically.
#pragma once

#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/visibility_map.h"

#include <vector>

#include <string>

namespace vantage::planners::visibility_map {

// Per x, y column of the belief: occupied, unknown or free above the floor, and where the column holds at least
// 1 % of the most probable column's target probability, that probability (viridis, with its colour bar); the true
// target outlined, the start, the views, the stops where a walk was cut short (the robot's safety stop) and the
// path through them, and the most probable column marked. `trajectory` is the episode's (the start, then every
// stop), `views` where each view was taken. `scale`: at least this many pixels a cell (more where the grid is
// small).
std::string encode_top_down_png(const World& belief, const ProbabilityMap& probability,
                                const std::vector<Eigen::Vector2d>& trajectory, const std::vector<Eigen::Vector2d>& views,
                                const std::vector<Eigen::Vector3i>& true_target_voxels, int scale = 4);

// Σ over pan and tilt of the votes at camera height level `level` (viridis, with its colour bar).
std::string encode_visibility_slice_png(const VisibilityMap& map, int level, int scale = 4);

}  // namespace vantage::planners::visibility_map
