// The OctoMap peer: a view scored the way volumetric information-gain planners score one today, one
// OcTree::castRay per pixel with ignoreUnknownCells = false (the ray stops at the first occupied or the first
// unknown cell), and the pixel classes counted from where each ray ended.
#pragma once

#include "engine/evaluator.h"

#include <octomap/OcTree.h>

#include <vector>

namespace vantage::peers {

// Pixel counts of one view: occupied_px (castRay cannot tell landmarks from occupied: every solid hit is
// occupied), unknown_px (the ray stopped at an unknown cell inside `world`'s bounds) and background_px (it left
// the bounds: OctoMap sees unobserved space there, Vantage sees the end of the world). `threads` workers cast the
// rows in parallel (0 = all cores).
ViewCounts castray_counts(const octomap::OcTree& tree, const World& world, const Camera& camera, const Pose& pose,
                          int threads);

// Collapses Vantage's classes onto what castRay can tell apart (landmark → occupied) for comparing counts.
ViewCounts as_castray_classes(const ViewCounts& counts);

}  // namespace vantage::peers
